<scene>
  <description text="A ball dropped on a floor, another thrown at a wall (its normal not unit)."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="simple" COR="0.6"/>
  <particle m="1" px="0" py="0.5" vx="0.3" vy="-2" fixed="0" radius="0.1"/>
  <particle m="2" px="1" py="0" vx="2" vy="0" fixed="0" radius="0.15"/>
  <halfplane px="0" py="-0.5" nx="0" ny="1"/>
  <halfplane px="1.5" py="0" nx="-2" ny="0"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
