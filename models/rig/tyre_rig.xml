<!--
  Flat-track tyre test rig (sim/tyre_rig.py): one wheel module of the vehicle under a carriage
  that runs along x at a set speed and is free to move vertically under its load. The module's
  steering angle sets the slip angle, the wheel's speed the slip ratio; the tyre force is the
  vehicle's own (sim/tyre.py). Not part of the vehicle (models/*.xml), so no Drive depends on it.
-->
<mujoco model="odobench_tyre_rig">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast"/>

  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05"/>
    <body name="carriage" pos="0 0 0.32">
      <joint name="rig_x" type="slide" axis="1 0 0"/>
      <joint name="rig_z" type="slide" axis="0 0 1"/>
      <!-- 378 kg + the 35 kg module: the vehicle's static front wheel load, about 4.05 kN -->
      <inertial pos="0 0 0" mass="378" diaginertia="10 10 10"/>
      <body name="FL_module">
        <joint name="FL_steer" type="hinge" axis="0 0 1" range="-1.5707963267948966 1.5707963267948966"
               damping="5" armature="0.5"/>
        <geom type="cylinder" size="0.06 0.12" contype="0" conaffinity="0" mass="12"/>
        <site name="FL_contact" pos="0 0 -0.32" size="0.02"/>
        <body name="FL_wheel">
          <joint name="FL_drive" type="hinge" axis="0 1 0" damping="0.5" armature="0.2"/>
          <geom name="FL_tyre" type="sphere" size="0.32" mass="23" condim="1" priority="1"
                solref="0.02 1" solimp="0.9 0.95 0.001"/>
          <site name="FL_load" size="0.35"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="rig_x" joint="rig_x" kv="200000"/>
    <position name="FL_steer" joint="FL_steer" kp="600" kv="60"
              ctrlrange="-1.5707963267948966 1.5707963267948966" forcerange="-1500 1500"/>
    <!-- stiffer than the vehicle's drive servo, so that the wheel holds its slip up to the limit -->
    <velocity name="FL_drive" joint="FL_drive" kv="100000"/>
  </actuator>

  <sensor>
    <velocimeter name="FL_contact_vel" site="FL_contact"/>
    <touch name="FL_load" site="FL_load"/>
  </sensor>
</mujoco>
