<?xml version="1.0" encoding="UTF-8"?>
<Model name="arm" format="1">
  <Bodies>
    <Body name="ground" ground="true">
      <Marker name="base" location="0 0 0"/>
    </Body>
    <Body name="arm">
      <mass>1</mass>
      <mass_center>0.1 0 0</mass_center>
      <inertia>0.01 0.01 0.01 0 0 0</inertia>
      <Marker name="EM" location="0.3 0 -0.02"/>
      <Marker name="EL" location="0.3 0 0.02"/>
    </Body>
  </Bodies>
  <Joints>
    <Joint name="pin" parent="ground" child="arm" location_in_parent="0 0 0">
      <Rotation coordinate="q" axis="0 0 1"/>
    </Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="q" default="0" min="-3" max="3"/>
  </Coordinates>
  <Muscles>
    <Mus