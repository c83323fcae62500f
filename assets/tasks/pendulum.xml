<!-- Inverted pendulum balance (known-answer task for the PPO trainer; cf. Gym InvertedPendulum).
     A 1 kg cart on a 2 m rail carries a 0.1 kg, 0.6 m pole on a hinge; a motor pushes the cart
     with up to 10 N. qpos = [cart x (m), pole angle (rad, 0 = upright, + tilts toward +x)]. -->
<mujoco model="pendulum">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.02" integrator="RK4"/>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.7 0.5 0.3 1"/>
    <joint damping="0.01"/>
  </default>
  <worldbody>
    <light pos="0 -2 3" dir="0 1 -1"/>
    <geom name="rail" type="capsule" fromto="-1 0 0 1 0 0" size="0.02" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1"/>
      <geom name="cart" type="box" size="0.1 0.05 0.05" mass="1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.6" size="0.03" mass="0.1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slider" gear="10" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
