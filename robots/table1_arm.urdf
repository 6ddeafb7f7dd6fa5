<robot name="table1_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="base">
      <geometry>
        <cylinder radius="0.03" length="0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.005" rpy="0.0 0.0 0.0"/>
      <material name="base"/>
    </visual>
    <collision name="base">
      <geometry>
        <cylinder radius="0.03" length="0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.005" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="link1_d">
      <geometry>
        <cylinder radius="0.01" length="0.06"/>
      </geometry>
      <origin xyz="0.0 0.0 0.03" rpy="0.0 0.0 0.0"/>
      <material name="robot"/>
    </visual>
    <visual name="link1_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.06" rpy="0.0 0.0 0.0"/>
      <material name="robot"/>
    </visual>
    <collision name="link1_d">
      <geometry>
        <cylinder radius="0.01" length="0.06"/>
      </geometry>
      <origin xyz="0.0 0.0 0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="link1_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.06" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="link2_a">
      <geometry>
        <cylinder radius="0.01" length="0.2"/>
      </geometry>
      <origin xyz="0.1 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="robot"/>
    </visual>
    <visual name="link2_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.2 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="robot"/>
    </visual>
    <collision name="link2_a">
      <geometry>
        <cylinder radius="0.01" length="0.2"/>
      </geometry>
      <origin xyz="0.1 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
    <collision name="link2_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.2 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="link3_a">
      <geometry>
        <cylinder radius="0.01" length="0.12"/>
      </geometry>
      <origin xyz="0.06 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="robot"/>
    </visual>
    <visual name="link3_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.12 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="robot"/>
    </visual>
    <collision name="link3_a">
      <geometry>
        <cylinder radius="0.01" length="0.12"/>
      </geometry>
      <origin xyz="0.06 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
    <collision name="link3_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.12 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="link4_a">
      <geometry>
        <cylinder radius="0.01" length="0.06"/>
      </geometry>
      <origin xyz="0.03 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="robot"/>
    </visual>
    <visual name="link4_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.06 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="robot"/>
    </visual>
    <collision name="link4_a">
      <geometry>
        <cylinder radius="0.01" length="0.06"/>
      </geometry>
      <origin xyz="0.03 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
    <collision name="link4_end">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="0.06 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="link5_a">
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
      <origin xyz="0.025 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="robot"/>
    </visual>
    <collision name="link5_a">
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
      <origin xyz="0.025 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.01"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0001" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual name="tool_tip">
      <geometry>
        <sphere radius="0.006"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="tool"/>
    </visual>
    <collision name="tool_tip">
      <geometry>
        <sphere radius="0.006"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10.0" velocity="3.141592653589793" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.06" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10.0" velocity="3.141592653589793" lower="0.0" upper="2.6179938779914944"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.2 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10.0" velocity="3.141592653589793" lower="-1.5707963267948966" upper="1.5707963267948966"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.12 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10.0" velocity="3.9269908169872414" lower="-2.356194490192345" upper="2.356194490192345"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.06 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10.0" velocity="3.9269908169872414" lower="-1.3962634015954636" upper="1.3962634015954636"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link5"/>
    <child link="tool"/>
    <origin xyz="0.05 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
  </joint>
  <material name="robot">
    <color rgba="1.0 0.55 0.0 1.0"/>
  </material>
  <material name="base">
    <color rgba="0.35 0.35 0.38 1.0"/>
  </material>
  <material name="tool">
    <color rgba="0.85 0.1 0.1 1.0"/>
  </material>
</robot>
