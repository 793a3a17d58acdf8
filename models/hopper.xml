<!--
  A planar one-legged hopper for the robot domain (docs/domains.md, "Your own robot"): not a snake.

  A torso (4 kg box) that moves in the vertical (x, z) plane only: two unactuated slides (rootx,
  rootz) and an unactuated hinge (rooty) instead of a free joint. Below it a leg: a hinge at the hip
  (actuated, swings the leg fore and aft, with a spring that keeps the torso upright when no torque
  is held) and a piston, a slide along the leg (actuated, shortens or extends the leg), ending in a
  flat foot. The foot rests on the ground at x = 0; the torso's origin is the measured point.

  * motors: hip gear 5 (ApplyForces value 1 = 5 N m), piston gear 30 (1 = 30 N), values clamped to
    -10..10: a held piston value of 2 or more (60 N) lifts the 5.5 kg above the piston; 10 throws
    the torso upward hard enough to leave the ground.
  * a positive hip value swings the foot backwards (and the torso leans forwards, +x); a positive
    piston value extends the leg.
  * joints: hip range +-30 degrees, stiffness 150 N m/rad, damping 2; piston range -0.2..0.2 m,
    damping 20 N s/m; the root joints have no damping (the hopper flies and slides freely).
  * the same numerics as the snake: time step 5 ms, implicit integrator, Newton solver, elliptic
    friction cone, impratio 10 and 10 noslip iterations, so that a pose held by friction comes to
    rest.
-->
<mujoco model="hopper">
  <compiler angle="degree"/>
  <option timestep="0.005" integrator="implicit" solver="Newton" cone="elliptic" impratio="10"
          noslip_iterations="10" gravity="0 0 -9.81"/>
  <size nstack="100000" nconmax="100" njmax="1000"/>
  <default>
    <joint limited="true" damping="2"/>
    <geom friction="1 0.005 0.0001" rgba="0.3 0.45 0.75 1"/>
  </default>
  <worldbody>
    <light pos="0 0 20" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 1" rgba="0.8 0.8 0.8 1"/>
    <body name="torso" pos="0 0 1.2">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" damping="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false" damping="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" damping="0"/>
      <geom name="torso" type="box" size="0.3 0.15 0.1" mass="4"/>
      <body name="thigh" pos="0 0 -0.1">
        <joint name="hip" type="hinge" axis="0 1 0" range="-30 30" stiffness="150"/>
        <geom name="thigh" type="capsule" fromto="0 0 0 0 0 -0.5" size="0.05" mass="1"/>
        <body name="shin" pos="0 0 -0.5">
          <joint name="piston" type="slide" axis="0 0 -1" range="-0.2 0.2" damping="20"/>
          <geom name="shin" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04" mass="0.5"
                rgba="0.6 0.3 0.3 1"/>
          <geom name="foot" type="box" pos="0 0 -0.45" size="0.25 0.12 0.05" mass="1"
                rgba="0.6 0.3 0.3 1"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="hip" joint="hip" gear="5" ctrllimited="true" ctrlrange="-10 10"/>
    <motor name="piston" joint="piston" gear="30" ctrllimited="true" ctrlrange="-10 10"/>
  </actuator>
</mujoco>
