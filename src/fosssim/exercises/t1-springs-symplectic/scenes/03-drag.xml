<scene>
  <description text="Particles of different masses slowing down in a viscous medium."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="3" vy="1" fixed="0"/>
  <particle m="4" px="0" py="1" vx="3" vy="1" fixed="0"/>
  <particle m="0.5" px="0" py="2" vx="-2" vy="0.5" fixed="0"/>
  <dragdamping b="0.8"/>
</scene>
