<!-- FastGrasp whole-body robot: AgileX Bunker Mini base + Dobot CR5 arm (joint 4 locked) +
     LEAP Hand (right) with 9 touch sensors + wrist D435i camera. Written by the FastGrasp
     project from shared/robot/FACTS.md; chosen values (mount poses, gains, q4) are listed in
     docs/robot.md and docs/decisions.md. The hand blocks come from leap_right_hand.xml
     (spliced in at the @hand markers by fastgrasp_sim::robot_mjcf); the scene (table, object)
     is spliced in at @scene. Units: m, kg, rad, s.
     Timestep 1/480 s: 8 MuJoCo substeps per 60 Hz physics step, 32 per 15 Hz policy step. -->
<mujoco model="fastgrasp_robot">
  <compiler angle="radian" autolimits="true" eulerseq="XYZ"/>
  <option timestep="0.00208333333333" integrator="implicit" cone="elliptic" impratio="1"
          iterations="20" ls_iterations="10">
    <flag warmstart="enable"/>
  </option>
  <size memory="8M"/>
  <visual>
    <global offwidth="1280" offheight="960" azimuth="200" elevation="-25"/>
    <quality shadowsize="2048"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <default>
    <default class="robot_visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="arm">
      <joint axis="0 0 1" armature="0.1" damping="2.0" frictionloss="0.5"/>
      <position kp="2000" kv="120" forcerange="-300 300"/>
      <geom contype="8" conaffinity="13" rgba="0.85 0.85 0.88 1" group="1"/>
      <default class="wrist">
        <joint armature="0.05" damping="1.0" frictionloss="0.2"/>
        <position kp="500" kv="30" forcerange="-150 150"/>
      </default>
    </default>
    <default class="base">
      <geom contype="4" conaffinity="1" rgba="0.2 0.22 0.25 1" group="1"/>
    </default>
    <!-- @hand-defaults -->
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.58 0.6" rgb2="0.45 0.48 0.5" width="512" height="512"/>
    <material name="floor_mat" texture="grid" texrepeat="8 8" reflectance="0.05"/>
    <material name="table_mat" rgba="0.55 0.38 0.22 1"/>
    <!-- @scene-assets -->
  </asset>
  <worldbody>
    <light name="sun" pos="2 -1 4" dir="-0.3 0.2 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor_mat" contype="1" conaffinity="0" condim="3"/>
    <!-- Mobile base: planar (x, y, yaw) joints driven by velocity actuators at base_site;
         the chassis floats 1 cm above the floor (no track-ground contact is simulated):
         forward v_f and yaw rate v_y are tracked, the lateral velocity is held at 0 (no slip). -->
    <body name="base" pos="0 0 0">
      <joint name="base_x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="base_y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1" damping="0"/>
      <site name="base_site" pos="0 0 0.1455" size="0.01"/>
      <geom name="base_chassis" class="base" type="box" size="0.33 0.292 0.1355" pos="0 0 0.1455" mass="55"/>
      <geom name="base_track_l" class="robot_visual" type="box" size="0.33 0.04 0.07" pos="0 0.252 0.08" rgba="0.05 0.05 0.05 1"/>
      <geom name="base_track_r" class="robot_visual" type="box" size="0.33 0.04 0.07" pos="0 -0.252 0.08" rgba="0.05 0.05 0.05 1"/>
      <!-- CR5 arm, base_link on the chassis top, front-left (docs/robot.md: arm mount). -->
      <body name="cr5_base" pos="0.18 0.10 0.281" childclass="arm" gravcomp="1">
        <inertial pos="-7.9e-06 0.00313 0.028931" mass="0.9218" fullinertia="0.0015522 0.0013468 0.0022526 4.58e-08 -1.89e-07 -1.49e-06"/>
        <geom name="cr5_base_col" type="cylinder" size="0.10 0.05" pos="0 0 0.05"/>
        <body name="link1" pos="0 0 0.147" gravcomp="1">
          <inertial pos="1.7e-07 -0.003255 -0.007633" mass="1.61309" fullinertia="0.0054678 0.0052503 0.0034096 1.6e-09 -7.4e-08 -9.788e-05"/>
          <joint name="j1" range="-6.28 6.28"/>
          <geom name="link1_col" type="cylinder" size="0.08 0.085"/>
          <body name="link2" pos="0 0 0" euler="1.5708 1.5708 0" gravcomp="1">
            <inertial pos="-0.213515 -0.000174 0.142532" mass="5.52503" fullinertia="0.013539 0.175351 0.171156 -0.0001328 1.09e-06 -1.6e-07"/>
            <joint name="j2" range="-6.28 6.28"/>
            <geom name="link2_col_a" type="cylinder" size="0.07 0.09" pos="0 0 0.145"/>
            <geom name="link2_col_b" type="cylinder" size="0.065 0.215" pos="-0.2 0 0.15" euler="0 1.5708 0"/>
            <geom name="link2_col_c" type="cylinder" size="0.07 0.09" pos="-0.43 0 0.145"/>
            <body name="link3" pos="-0.427 -0.00034866 0" gravcomp="1">
              <inertial pos="-0.152342 0.000149 0.022683" mass="2.85389" fullinertia="0.0042623 0.0651295 0.0643864 5.98e-05 0.0014537 -1.4e-06"/>
              <joint name="j3" range="-2.792 2.792"/>
              <geom name="link3_col_a" type="cylinder" size="0.07 0.075" pos="0 0 0.02"/>
              <geom name="link3_col_b" type="cylinder" size="0.05 0.13" pos="-0.2 0 0.03" euler="0 1.5708 0"/>
              <geom name="link3_col_c" type="cylinder" size="0.05 0.075" pos="-0.355 0 0.02"/>
              <!-- joint 4 locked (paper §III Robot Setup): Link4's frame is the URDF origin rpy
                   (0, 0, -pi/2) followed by the fixed joint angle q4 about z, i.e. a single yaw of
                   q4 - pi/2. The value below is the link-4-horizontal lock at the default home
                   (q4 = -pi/2 - (q2 + q3) = -0.3708 rad); fastgrasp_sim::robot_mjcf rewrites it
                   from the env config (docs/robot.md: joint 4). -->
              <body name="link4" pos="-0.357 0.00034866 0.141" euler="0 0 -1.94159265358979" gravcomp="1">
                <inertial pos="5.6e-08 -0.002034 -0.001553" mass="0.67097" fullinertia="0.0016522 0.000679 0.0016121 7e-10 -2.8e-09 -3.933e-05"/>
                <geom name="link4_col" type="cylinder" size="0.055 0.0775" euler="1.5708 0 0"/>
                <body name="link5" pos="0 -0.116 0" euler="1.5708 0 0" childclass="wrist" gravcomp="1">
                  <inertial pos="1.7e-08 -0.006125 -0.001272" mass="0.74114" fullinertia="0.0021286 0.0007395 0.0020882 -3.05e-08 1.85e-08 5.385e-05"/>
                  <joint name="j5" range="-6.28 6.28"/>
                  <geom name="link5_col" type="cylinder" size="0.055 0.09" euler="1.5708 0 0"/>
                  <body name="link6" pos="0 0.105 0" euler="-1.5708 0 0" gravcomp="1">
                    <inertial pos="4.9e-11 9.38e-05 -0.019285" mass="0.15789" fullinertia="7.94e-05 7.917e-05 0.00013086 0 0 -9.6e-08"/>
                    <joint name="j6" range="-6.28 6.28"/>
                    <site name="flange" pos="0 0 0" size="0.008"/>
                    <geom name="link6_col" type="cylinder" size="0.045 0.02" pos="0 0 -0.02"/>
                    <!-- Hand mount: a 10 mm adapter disc; the palm's back face sits on it, the
                         palm's grasp normal (-z of the palm frame) along the flange +z, fingers
                         along flange +x, palm centred on the flange axis (docs/robot.md). -->
                    <body name="hand_mount" pos="0 0 0" gravcomp="1">
                      <geom name="adapter_col" type="cylinder" size="0.04 0.005" pos="0 0 0.005" mass="0.05"/>
                      <!-- D435i wrist camera: 7 cm behind the palm edge, looking along the
                           approach direction tilted 15 deg toward the fingers; MuJoCo cameras look
                           along -z with +y up; fovy = 58 deg (D435i depth VFOV). -->
                      <camera name="wrist_cam" pos="-0.07 0 0.03" xyaxes="0 1 0 0.965926 0 -0.258819" fovy="58"/>
                      <site name="wrist_cam_site" pos="-0.07 0 0.03" size="0.006" group="4"/>
                      <geom name="d435i" class="robot_visual" type="box" size="0.0125 0.045 0.0125" pos="-0.07 0 0.0175" rgba="0.1 0.1 0.1 1" mass="0.072"/>
                      <body name="hand_base" pos="0.049 -0.0355 0.022" quat="0 1 0 0" gravcomp="1">
                        <!-- @hand-body -->
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- @scene-bodies -->
  </worldbody>
  <contact>
    <exclude body1="cr5_base" body2="link2"/>
    <exclude body1="link2" body2="link4"/>
    <exclude body1="link3" body2="link5"/>
    <exclude body1="link4" body2="link6"/>
    <exclude body1="link5" body2="hand_mount"/>
    <exclude body1="link6" body2="palm"/>
    <exclude body1="hand_mount" body2="palm"/>
    <exclude body1="base" body2="cr5_base"/>
    <exclude body1="base" body2="link1"/>
  </contact>
  <actuator>
    <velocity name="base_forward" site="base_site" gear="1 0 0 0 0 0" kv="6000" ctrlrange="-1.3 1.3" forcerange="-4000 4000"/>
    <velocity name="base_lateral" site="base_site" gear="0 1 0 0 0 0" kv="6000" forcerange="-4000 4000"/>
    <velocity name="base_yaw_rate" site="base_site" gear="0 0 0 0 0 1" kv="600" ctrlrange="-1.0 1.0" forcerange="-2000 2000"/>
    <position name="a_j1" class="arm" joint="j1" ctrlrange="-6.28 6.28"/>
    <position name="a_j2" class="arm" joint="j2" ctrlrange="-6.28 6.28"/>
    <position name="a_j3" class="arm" joint="j3" ctrlrange="-2.792 2.792"/>
    <position name="a_j5" class="wrist" joint="j5" ctrlrange="-6.28 6.28"/>
    <position name="a_j6" class="wrist" joint="j6" ctrlrange="-6.28 6.28"/>
    <!-- @hand-actuators -->
  </actuator>
  <sensor>
    <!-- @hand-sensors -->
  </sensor>
</mujoco>
