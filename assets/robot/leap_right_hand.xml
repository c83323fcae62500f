<!-- LEAP Hand (right, 16 DOF), written by the FastGrasp project from the numbers in
     shared/robot/FACTS.md §2 (body offsets §2.2, ranges §2.3 (Menagerie/Playground column),
     inertials §2.6, tip boxes §2.10, actuator/joint parameters §2.9-style, chosen values in
     docs/decisions.md). Collision geometry is simplified boxes.
     This file is standalone (the palm fixed in the world, gravity on) so grasp synthesis can use it;
     the whole-body robot (fastgrasp_robot.xml) splices the blocks between the @-markers, so the
     hand has exactly one source of truth.
     Frames: palm frame = URDF palm_lower; fingers point along +x at q=0, thumb along +y,
     flexion curls the tips toward -z (the grasp side). qpos/actuator order:
     if(mcp,rot,pip,dip), mf(...), rf(...), th(cmc,axl,mcp,ipl). -->
<mujoco model="leap_right_hand">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002083333333" integrator="implicit" cone="elliptic" impratio="1"/>
  <default>
    <!-- @hand-defaults-begin -->
    <default class="leap">
      <joint axis="0 0 -1" damping="0.3" armature="0.00149376" frictionloss="0.02"/>
      <position kp="3.0" kv="0.03" forcerange="-0.95 0.95"/>
      <geom type="box" contype="16" conaffinity="13" friction="1.0 0.02 0.0001" condim="3"
            solref="0.008 1" solimp="0.95 0.99 0.001" rgba="0.25 0.25 0.28 1" group="1"/>
      <site group="4" rgba="1 0.2 0.2 0.3"/>
      <default class="leap_touch">
        <site type="box" group="4" rgba="0.1 0.9 0.1 0.25"/>
      </default>
    </default>
    <!-- @hand-defaults-end -->
  </default>
  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <body name="hand_root" pos="0 0 0.3" quat="0 1 0 0">
      <!-- @hand-body-begin -->
      <body name="palm" childclass="leap">
        <inertial pos="-0.049542 -0.042914 -0.010227" quat="0.565586 0.427629 -0.574956 0.408254" mass="0.237"
                  diaginertia="0.000407345 0.000304759 0.000180736"/>
        <geom name="palm_col" size="0.051 0.0605 0.0235" pos="-0.049 -0.0355 -0.0115"/>
        <site name="palm_center" pos="-0.049 -0.0355 -0.035" size="0.005" type="sphere"/>
        <site name="touch_palm" class="leap_touch" pos="-0.049 -0.0355 -0.036" size="0.045 0.05 0.008"/>
        <!-- index -->
        <body name="if_bs" pos="-0.007 0.023 -0.0187" quat="0.500003 0.5 0.5 -0.499997">
          <inertial pos="-0.022516 0.033882 0.016359" quat="0.388092 0.677951 -0.247713 0.573067" mass="0.044" diaginertia="1.74972e-05 1.61504e-05 7.21342e-06"/>
          <joint name="if_mcp" range="-0.314 2.23"/>
          <geom name="if_bs_col" size="0.012 0.015 0.012" pos="-0.0225 0.0339 0.0164"/>
          <body name="if_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
            <inertial pos="0.0075 -0.0002 -0.011" quat="0 0.707107 0 0.707107" mass="0.032" diaginertia="4.8853e-06 4.3733e-06 3.0933e-06"/>
            <joint name="if_rot" range="-1.047 1.047"/>
            <geom name="if_px_col" size="0.012 0.01 0.012" pos="0.0075 -0.0002 -0.011"/>
            <body name="if_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
              <inertial pos="0.0054215 -0.029148 0.015" quat="0.687228 0.687228 0.166487 0.166487" mass="0.037" diaginertia="8.28004e-06 8.1598e-06 5.39516e-06"/>
              <joint name="if_pip" range="-0.506 1.885"/>
              <geom name="if_md_col" size="0.011 0.02 0.011" pos="0 -0.018 0.0145"/>
              <site name="touch_if_md" class="leap_touch" pos="0 -0.018 0.0145" size="0.0125 0.021 0.0125"/>
              <body name="if_ds" pos="0 -0.0361 0.0002">
                <inertial pos="-0.0008794 -0.027019 0.014594" quat="0.702905 0.710643 -0.0212937 -0.0214203" mass="0.016" diaginertia="3.71863e-06 3.02396e-06 1.6518e-06"/>
                <joint name="if_dip" range="-0.366 2.042"/>
                <geom name="if_ds_col" size="0.01 0.012 0.011" pos="0 -0.012 0.0145"/>
                <!-- fingertip pads: torsional 0.05 m and rolling 0.0002 m as MuJoCo Playground's
                     LEAP tips (robot/FACTS.md 2.10); sliding 1.0 as every hand geom
                     (docs/decisions.md "object contacts") -->
                <geom name="if_tip_col" class="leap" friction="1.0 0.05 0.0002" size="0.01 0.016 0.012" pos="-0.0013 -0.0336 0.0145"/>
                <site name="touch_if_ds" class="leap_touch" pos="-0.0007 -0.026 0.0145" size="0.0115 0.025 0.0135"/>
                <site name="if_tip" pos="0 -0.05 0.015" size="0.004"/>
              </body>
            </body>
          </body>
        </body>
        <!-- middle -->
        <body name="mf_bs" pos="-0.0071 -0.0224 -0.0187" quat="0.500003 0.5 0.5 -0.499997">
          <inertial pos="-0.022516 0.033882 0.016359" quat="0.388092 0.677951 -0.247713 0.573067" mass="0.044" diaginertia="1.74972e-05 1.61504e-05 7.21342e-06"/>
          <joint name="mf_mcp" range="-0.314 2.23"/>
          <geom name="mf_bs_col" size="0.012 0.015 0.012" pos="-0.0225 0.0339 0.0164"/>
          <body name="mf_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
            <inertial pos="0.0075 -0.0002 -0.011" quat="0 0.707107 0 0.707107" mass="0.032" diaginertia="4.8853e-06 4.3733e-06 3.0933e-06"/>
            <joint name="mf_rot" range="-1.047 1.047"/>
            <geom name="mf_px_col" size="0.012 0.01 0.012" pos="0.0075 -0.0002 -0.011"/>
            <body name="mf_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
              <inertial pos="0.0054215 -0.029148 0.015" quat="0.687228 0.687228 0.166487 0.166487" mass="0.037" diaginertia="8.28004e-06 8.1598e-06 5.39516e-06"/>
              <joint name="mf_pip" range="-0.506 1.885"/>
              <geom name="mf_md_col" size="0.011 0.02 0.011" pos="0 -0.018 0.0145"/>
              <site name="touch_mf_md" class="leap_touch" pos="0 -0.018 0.0145" size="0.0125 0.021 0.0125"/>
              <body name="mf_ds" pos="0 -0.0361 0.0002">
                <inertial pos="-0.0008794 -0.027019 0.014594" quat="0.702905 0.710643 -0.0212937 -0.0214203" mass="0.016" diaginertia="3.71863e-06 3.02396e-06 1.6518e-06"/>
                <joint name="mf_dip" range="-0.366 2.042"/>
                <geom name="mf_ds_col" size="0.01 0.012 0.011" pos="0 -0.012 0.0145"/>
                <geom name="mf_tip_col" friction="1.0 0.05 0.0002" size="0.01 0.016 0.012" pos="-0.0013 -0.0336 0.0145"/>
                <site name="touch_mf_ds" class="leap_touch" pos="-0.0007 -0.026 0.0145" size="0.0115 0.025 0.0135"/>
                <site name="mf_tip" pos="0 -0.05 0.015" size="0.004"/>
              </body>
            </body>
          </body>
        </body>
        <!-- ring -->
        <body name="rf_bs" pos="-0.00709 -0.0678 -0.0187" quat="0.500003 0.5 0.5 -0.499997">
          <inertial pos="-0.022516 0.033882 0.016359" quat="0.388092 0.677951 -0.247713 0.573067" mass="0.044" diaginertia="1.74972e-05 1.61504e-05 7.21342e-06"/>
          <joint name="rf_mcp" range="-0.314 2.23"/>
          <geom name="rf_bs_col" size="0.012 0.015 0.012" pos="-0.0225 0.0339 0.0164"/>
          <body name="rf_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
            <inertial pos="0.0075 -0.0002 -0.011" quat="0 0.707107 0 0.707107" mass="0.032" diaginertia="4.8853e-06 4.3733e-06 3.0933e-06"/>
            <joint name="rf_rot" range="-1.047 1.047"/>
            <geom name="rf_px_col" size="0.012 0.01 0.012" pos="0.0075 -0.0002 -0.011"/>
            <body name="rf_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
              <inertial pos="0.0054215 -0.029148 0.015" quat="0.687228 0.687228 0.166487 0.166487" mass="0.037" diaginertia="8.28004e-06 8.1598e-06 5.39516e-06"/>
              <joint name="rf_pip" range="-0.506 1.885"/>
              <geom name="rf_md_col" size="0.011 0.02 0.011" pos="0 -0.018 0.0145"/>
              <site name="touch_rf_md" class="leap_touch" pos="0 -0.018 0.0145" size="0.0125 0.021 0.0125"/>
              <body name="rf_ds" pos="0 -0.03609 0.0002">
                <inertial pos="-0.0008794 -0.027019 0.014594" quat="0.702905 0.710643 -0.0212937 -0.0214203" mass="0.016" diaginertia="3.71863e-06 3.02396e-06 1.6518e-06"/>
                <joint name="rf_dip" range="-0.366 2.042"/>
                <geom name="rf_ds_col" size="0.01 0.012 0.011" pos="0 -0.012 0.0145"/>
                <geom name="rf_tip_col" friction="1.0 0.05 0.0002" size="0.01 0.016 0.012" pos="-0.0013 -0.0336 0.0145"/>
                <site name="touch_rf_ds" class="leap_touch" pos="-0.0007 -0.026 0.0145" size="0.0115 0.025 0.0135"/>
                <site name="rf_tip" pos="0 -0.05 0.015" size="0.004"/>
              </body>
            </body>
          </body>
        </body>
        <!-- thumb -->
        <body name="th_mp" pos="-0.0693 -0.0012 -0.0216" quat="0.707109 0 0.707105 0">
          <inertial pos="0.0075 -0.0002 -0.011" quat="0 0.707107 0 0.707107" mass="0.032" diaginertia="4.8853e-06 4.3733e-06 3.0933e-06"/>
          <joint name="th_cmc" range="-0.349 2.094"/>
          <geom name="th_mp_col" size="0.012 0.01 0.012" pos="-0.0075 -0.0002 -0.011"/>
          <body name="th_bs" pos="0 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
            <inertial pos="0 0 -0.0070806" quat="0.707107 0.707107 0 0" mass="0.003" diaginertia="6.1932e-07 5.351e-07 2.1516e-07"/>
            <joint name="th_axl" range="-0.349 2.094"/>
            <body name="th_px" pos="0 0.0145 -0.017" quat="0.707109 -0.707105 0 0">
              <inertial pos="-0.0020593 0.015912 -0.013733" quat="0.698518 0.697382 -0.104933 0.121324" mass="0.038" diaginertia="9.87104e-06 9.32653e-06 4.36203e-06"/>
              <joint name="th_mcp" range="-0.47 2.443"/>
              <geom name="th_px_col" size="0.011 0.02 0.011" pos="0 0.023 -0.0145"/>
              <site name="touch_th_px" class="leap_touch" pos="0 0.023 -0.0145" size="0.0125 0.022 0.0125"/>
              <body name="th_ds" pos="0 0.0466 0.0002" quat="1.32679e-06 0 0 1">
                <inertial pos="0.00096191 -0.024203 -0.014419" quat="0.35287 0.311272 -0.632839 0.614904" mass="0.049" diaginertia="2.08591e-05 2.0402e-05 4.71335e-06"/>
                <joint name="th_ipl" range="-1.34 1.88"/>
                <geom name="th_ds_col" size="0.01 0.015 0.011" pos="0 -0.015 -0.0145"/>
                <geom name="th_tip_col" friction="1.0 0.05 0.0002" size="0.01 0.016 0.012" pos="-0.0013 -0.0456 -0.0145"/>
                <site name="touch_th_ds" class="leap_touch" pos="-0.0007 -0.035 -0.0145" size="0.0115 0.032 0.0135"/>
                <site name="th_tip" pos="0 -0.06 -0.015" size="0.004"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- @hand-body-end -->
    </body>
  </worldbody>
  <actuator>
    <!-- @hand-actuators-begin -->
    <position name="a_if_mcp" class="leap" joint="if_mcp" ctrlrange="-0.314 2.23"/>
    <position name="a_if_rot" class="leap" joint="if_rot" ctrlrange="-1.047 1.047"/>
    <position name="a_if_pip" class="leap" joint="if_pip" ctrlrange="-0.506 1.885"/>
    <position name="a_if_dip" class="leap" joint="if_dip" ctrlrange="-0.366 2.042"/>
    <position name="a_mf_mcp" class="leap" joint="mf_mcp" ctrlrange="-0.314 2.23"/>
    <position name="a_mf_rot" class="leap" joint="mf_rot" ctrlrange="-1.047 1.047"/>
    <position name="a_mf_pip" class="leap" joint="mf_pip" ctrlrange="-0.506 1.885"/>
    <position name="a_mf_dip" class="leap" joint="mf_dip" ctrlrange="-0.366 2.042"/>
    <position name="a_rf_mcp" class="leap" joint="rf_mcp" ctrlrange="-0.314 2.23"/>
    <position name="a_rf_rot" class="leap" joint="rf_rot" ctrlrange="-1.047 1.047"/>
    <position name="a_rf_pip" class="leap" joint="rf_pip" ctrlrange="-0.506 1.885"/>
    <position name="a_rf_dip" class="leap" joint="rf_dip" ctrlrange="-0.366 2.042"/>
    <position name="a_th_cmc" class="leap" joint="th_cmc" ctrlrange="-0.349 2.094"/>
    <position name="a_th_axl" class="leap" joint="th_axl" ctrlrange="-0.349 2.094"/>
    <position name="a_th_mcp" class="leap" joint="th_mcp" ctrlrange="-0.47 2.443"/>
    <position name="a_th_ipl" class="leap" joint="th_ipl" ctrlrange="-1.34 1.88"/>
    <!-- @hand-actuators-end -->
  </actuator>
  <sensor>
    <!-- @hand-sensors-begin -->
    <touch name="t_palm" site="touch_palm"/>
    <touch name="t_if_md" site="touch_if_md"/>
    <touch name="t_if_ds" site="touch_if_ds"/>
    <touch name="t_mf_md" site="touch_mf_md"/>
    <touch name="t_mf_ds" site="touch_mf_ds"/>
    <touch name="t_rf_md" site="touch_rf_md"/>
    <touch name="t_rf_ds" site="touch_rf_ds"/>
    <touch name="t_th_px" site="touch_th_px"/>
    <touch name="t_th_ds" site="touch_th_ds"/>
    <!-- @hand-sensors-end -->
  </sensor>
</mujoco>
