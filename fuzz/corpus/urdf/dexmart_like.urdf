<?xml version="1.0"?>
<!-- DEXMART-like hand for floatgrasp: 5 fingers x (abduction + 3 flexion) revolute joints.
     Index/middle kinematics from Palli et al., IJRR 33(5) 2014; ring/little scaled 0.95/0.80 of
     the middle finger; thumb placed for opposition. Geometry documented in README.md here.
     Frames: palm x toward the thumb side, y toward the fingers, z out of the palm (grasp side). -->
<robot name="dexmart_like">
  <link name="palm">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.09 0.02"/></geometry>
    </collision>
  </link>
  <link name="palm_camera"/>
  <joint name="palm_camera_joint" type="fixed">
    <parent link="palm"/>
    <child link="palm_camera"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="thumb_knuckle">
    <collision>
      <origin xyz="0 0.009 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.018"/></geometry>
    </collision>
  </link>
  <link name="thumb_proximal">
    <collision>
      <origin xyz="0 0.019 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="thumb_middle">
    <collision>
      <origin xyz="0 0.014 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.028"/></geometry>
    </collision>
  </link>
  <link name="thumb_distal">
    <collision>
      <origin xyz="0 0.01425 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.0285"/></geometry>
    </collision>
  </link>
  <link name="thumb_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
    </collision>
  </link>
  <joint name="thumb_abd" type="revolute">
    <parent link="palm"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0.038 -0.02 0" rpy="0.653183 -0.540142 -1.07717"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.261799388" upper="1.308996939" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="thumb_mcp" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0.018 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.087266463" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="thumb_pip" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_middle"/>
    <origin xyz="0 0.038 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="thumb_dip" type="revolute">
    <parent link="thumb_middle"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0.028 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="0.785398163" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_distal"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0.0285 0" rpy="0 0 0"/>
  </joint>
  <link name="index_knuckle">
    <collision>
      <origin xyz="0 0.009 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.018"/></geometry>
    </collision>
  </link>
  <link name="index_proximal">
    <collision>
      <origin xyz="0 0.019 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="index_middle">
    <collision>
      <origin xyz="0 0.014 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.028"/></geometry>
    </collision>
  </link>
  <link name="index_distal">
    <collision>
      <origin xyz="0 0.01425 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.0285"/></geometry>
    </collision>
  </link>
  <link name="index_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
    </collision>
  </link>
  <joint name="index_abd" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.027 0.045 0" rpy="0 0 -0.08"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="index_mcp" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0.018 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.087266463" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="index_pip" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0.038 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="index_dip" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0.028 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="0.785398163" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_distal"/>
    <child link="index_tip"/>
    <origin xyz="0 0.0285 0" rpy="0 0 0"/>
  </joint>
  <link name="middle_knuckle">
    <collision>
      <origin xyz="0 0.009 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.018"/></geometry>
    </collision>
  </link>
  <link name="middle_proximal">
    <collision>
      <origin xyz="0 0.02 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="middle_middle">
    <collision>
      <origin xyz="0 0.014 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.028"/></geometry>
    </collision>
  </link>
  <link name="middle_distal">
    <collision>
      <origin xyz="0 0.01425 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.0285"/></geometry>
    </collision>
  </link>
  <link name="middle_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
    </collision>
  </link>
  <joint name="middle_abd" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0.009 0.047 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="middle_mcp" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0.018 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.087266463" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="middle_pip" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0.04 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="middle_dip" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0.028 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="0.785398163" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_distal"/>
    <child link="middle_tip"/>
    <origin xyz="0 0.0285 0" rpy="0 0 0"/>
  </joint>
  <link name="ring_knuckle">
    <collision>
      <origin xyz="0 0.00855 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.007" length="0.0171"/></geometry>
    </collision>
  </link>
  <link name="ring_proximal">
    <collision>
      <origin xyz="0 0.019 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0065" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="ring_middle">
    <collision>
      <origin xyz="0 0.0133 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0065" length="0.0266"/></geometry>
    </collision>
  </link>
  <link name="ring_distal">
    <collision>
      <origin xyz="0 0.013535 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0065" length="0.02707"/></geometry>
    </collision>
  </link>
  <link name="ring_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="ring_abd" type="revolute">
    <parent link="palm"/>
    <child link="ring_knuckle"/>
    <origin xyz="-0.009 0.045 0" rpy="0 0 0.06"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="ring_mcp" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0.0171 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.087266463" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="ring_pip" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0.038 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="ring_dip" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0.0266 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="0.785398163" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_distal"/>
    <child link="ring_tip"/>
    <origin xyz="0 0.02707 0" rpy="0 0 0"/>
  </joint>
  <link name="little_knuckle">
    <collision>
      <origin xyz="0 0.0072 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.006" length="0.0144"/></geometry>
    </collision>
  </link>
  <link name="little_proximal">
    <collision>
      <origin xyz="0 0.016 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0055" length="0.032"/></geometry>
    </collision>
  </link>
  <link name="little_middle">
    <collision>
      <origin xyz="0 0.0112 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0055" length="0.0224"/></geometry>
    </collision>
  </link>
  <link name="little_distal">
    <collision>
      <origin xyz="0 0.0114 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.0055" length="0.0228"/></geometry>
    </collision>
  </link>
  <link name="little_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.007"/></geometry>
    </collision>
  </link>
  <joint name="little_abd" type="revolute">
    <parent link="palm"/>
    <child link="little_knuckle"/>
    <origin xyz="-0.027 0.04 0" rpy="0 0 0.14"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="little_mcp" type="revolute">
    <parent link="little_knuckle"/>
    <child link="little_proximal"/>
    <origin xyz="0 0.0144 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.087266463" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="little_pip" type="revolute">
    <parent link="little_proximal"/>
    <child link="little_middle"/>
    <origin xyz="0 0.032 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="1.483529864" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="little_dip" type="revolute">
    <parent link="little_middle"/>
    <child link="little_distal"/>
    <origin xyz="0 0.0224 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.000000000" upper="0.785398163" effort="1.0" velocity="3.0"/>
  </joint>
  <joint name="little_tip_joint" type="fixed">
    <parent link="little_distal"/>
    <child link="little_tip"/>
    <origin xyz="0 0.0228 0" rpy="0 0 0"/>
  </joint>
</robot>
