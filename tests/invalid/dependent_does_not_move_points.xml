<?xml version="1.0" encoding="UTF-8"?>
<Model name="chain" format="1">
  <Bodies>
    <Body name="ground" ground="true"/>
    <Body name="link">
      <mass>1</mass>
      <mass_center>0 0 0</mass_center>
      <inertia>0.01 0.01 0.01 0 0 0</inertia>
    </Body>
    <Body name="blade">
      <mass>0.7</mass>
      <mass_center>0 0 0</mass_center>
      <inertia>0.001 0.001 0.001 0 0 0</inertia>
    </Body>
    <Body name="arm">
      <mass>2</mass>
      <mass_center>0 -0.15 0</mass_center>
      <inertia>0.013 0.002 0.013 0 0 0</inertia>
    </Body>
  </Bodies>
  <Joints>
    <Joint name="j1" parent="ground" child="link" location_in_parent="0 0 0">
      <Rotation coordinate="a" axis="0 1 0"/>
    </Joint>
    <Joint name="j2" parent="link" child="blade" location_in_parent="0.2 0 0">
      <Rotation coordinate="b" axis="0 0 1"/>
      <Rotation coordinate="c" axis="1 0 0"/>
    </Joint>
    <Joint name="j3" parent="blade" child="arm" location_in_parent="0 -0.03 0">
      <Rotation coordinate="d" axis="0 0 1"/>
    </Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="a" default="0" min="-1" max="1"/>
    <Coordinate name="b" default="0" min="-1" max="1"/>
    <Coordinate name="c" default="0" min="-1" max="1"/>
    <Coordinate name="d" default="0" min="-1" max="2"/>
  </Coordinates>
  <Constraints>
    <EllipsoidContact name="glide" body="ground" center="0 -0.15 0.06" radii="0.15 0.2 0.09" dependent="b d">
      <Point name="TS" body="blade" location="-0.12 -0.02 -0.03"/>
      <Point name="AI" body="blade" location="-0.12 -0.12 -0.03"/>
    </EllipsoidContact>
  </Constraints>
</Model>
