<?xml version="1.0"?>
<!-- An example quadrotor for the edgefly simulator, AscTec Hummingbird-like ('+' layout as in
     RotorS hummingbird.xacro): 0.68 kg, 0.17 m arms, rotors front/left/back/right with alternating
     spin. Frames: base_link is body FLU (x nose, z up) with its origin at the CoM; only base_link's
     <inertial> is used. Rotor spin: joint axis +z = counter-clockwise seen from above, -z = clockwise. -->
<robot name="quadrotor">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.007" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.012"/>
    </inertial>
    <visual>
      <geometry><box size="0.15 0.15 0.05"/></geometry>
    </visual>
  </link>

  <!-- Motor and aero constants (edgefly extension, see docs/vehicle.md); units as in firefly.urdf. -->
  <edgefly_multirotor motor_constant="8.54858e-06" moment_constant="0.016"
                      time_constant_up="0.0125" time_constant_down="0.025"
                      max_rot_velocity="838" rotor_drag_coefficient="8.06428e-05"
                      body_drag="0.01 0.01 0.015"/>

  <!-- rotor 0 (front, cw): hub at 0.170 m from the CoM, 0 deg from the nose -->
  <joint name="rotor_0_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_0"/>
    <origin xyz="0.17000000 0.00000000 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="rotor_0">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 1 (left, ccw): hub at 0.170 m from the CoM, 90 deg from the nose -->
  <joint name="rotor_1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0.00000000 0.17000000 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="rotor_1">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 2 (back, cw): hub at 0.170 m from the CoM, 180 deg from the nose -->
  <joint name="rotor_2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="-0.17000000 0.00000000 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="rotor_2">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 3 (right, ccw): hub at 0.170 m from the CoM, 270 deg from the nose -->
  <joint name="rotor_3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="0.00000000 -0.17000000 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="rotor_3">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>
</robot>
