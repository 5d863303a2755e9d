<?xml version="1.0"?>
<!-- AscTec Firefly hexacopter for the edgefly simulator, with the published figures that RotorS
     (firefly.xacro) uses: 1.5 kg, 0.215 m arms, six rotors 60 deg apart with alternating spin.
     Frames: base_link is body FLU (x nose, z up) with its origin at the CoM. Only base_link's
     <inertial> is used (one rigid body; the rotor links carry none). Rotor spin comes from each
     joint's axis: +z = counter-clockwise seen from above, -z = clockwise.
     Note: these published inertia figures do not satisfy the triangle inequality
     (ixx + iyy < izz); they are kept as published for comparability with RotorS. -->
<robot name="firefly">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0347563" ixy="0" ixz="0" iyy="0.0458929" iyz="0" izz="0.0977"/>
    </inertial>
    <visual>
      <geometry><box size="0.25 0.25 0.08"/></geometry>
    </visual>
  </link>

  <!-- Motor and aero constants (edgefly extension, see docs/vehicle.md):
       motor_constant [N/(rad/s)^2] thrust f = k_f w^2; moment_constant [m] yaw moment = k_m f;
       time constants [s] of the first-order motor lag up/down; max_rot_velocity [rad/s];
       rotor_drag_coefficient [N/((rad/s)(m/s))] RotorS in-plane rotor drag; body_drag [N/(m/s)]
       linear drag per body axis (an estimate for the airframe; RotorS has none). -->
  <edgefly_multirotor motor_constant="8.54858e-06" moment_constant="0.016"
                      time_constant_up="0.0125" time_constant_down="0.025"
                      max_rot_velocity="838" rotor_drag_coefficient="8.06428e-05"
                      body_drag="0.02 0.02 0.03"/>

  <!-- rotor 0 (front_left, ccw): hub at 0.215 m from the CoM, 30 deg from the nose -->
  <joint name="rotor_0_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_0"/>
    <origin xyz="0.18619546 0.10750000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="rotor_0">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 1 (left, cw): hub at 0.215 m from the CoM, 90 deg from the nose -->
  <joint name="rotor_1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0.00000000 0.21500000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="rotor_1">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 2 (back_left, ccw): hub at 0.215 m from the CoM, 150 deg from the nose -->
  <joint name="rotor_2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="-0.18619546 0.10750000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="rotor_2">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 3 (back_right, cw): hub at 0.215 m from the CoM, 210 deg from the nose -->
  <joint name="rotor_3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="-0.18619546 -0.10750000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="rotor_3">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 4 (right, ccw): hub at 0.215 m from the CoM, 270 deg from the nose -->
  <joint name="rotor_4_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_4"/>
    <origin xyz="0.00000000 -0.21500000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="rotor_4">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>

  <!-- rotor 5 (front_right, cw): hub at 0.215 m from the CoM, 330 deg from the nose -->
  <joint name="rotor_5_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_5"/>
    <origin xyz="0.18619546 -0.10750000 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="rotor_5">
    <visual>
      <geometry><cylinder radius="0.100" length="0.005"/></geometry>
    </visual>
  </link>
</robot>
