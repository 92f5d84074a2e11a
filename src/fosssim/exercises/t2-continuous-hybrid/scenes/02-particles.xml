<scene>
  <description text="A fast head-on pair; an overlapping pair moving apart must not collide."/>
  <duration time="0.3"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="continuous-time" COR="1"/>
  <particle m="1" px="-0.5" py="0" vx="30" vy="0" fixed="0" radius="0.05"/>
  <particle m="2" px="0.5" py="0.02" vx="-30" vy="0" fixed="0" radius="0.05"/>
  <particle m="1" px="0" py="1" vx="-1" vy="0" fixed="0" radius="0.1"/>
  <particle m="1" px="0.15" py="1" vx="1" vy="0" fixed="0" radius="0.1"/>
</scene>
