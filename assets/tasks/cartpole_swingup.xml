<!-- Cart-pole swing-up (known-answer task for the PPO trainer; cf. DeepMind Control cartpole).
     A 1 kg cart on a rail limited to +-2.5 m carries a 0.1 kg, 1 m pole on an undamped-ish
     hinge; a motor pushes the cart with up to 10 N. The pole starts hanging down (angle pi).
     qpos = [cart x (m), pole angle (rad, 0 = upright)]. -->
<mujoco model="cartpole_swingup">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" integrator="RK4"/>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.7 0.5 0.3 1"/>
  </default>
  <worldbody>
    <light pos="0 -4 4" dir="0 1 -1"/>
    <geom name="rail" type="capsule" fromto="-2.6 0 0 2.6 0 0" size="0.02" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" range="-2.5 2.5" damping="0.0005"/>
      <geom name="cart" type="box" size="0.2 0.075 0.05" mass="1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" damping="0.0005"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 1" size="0.045" mass="0.1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slider" gear="10" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
