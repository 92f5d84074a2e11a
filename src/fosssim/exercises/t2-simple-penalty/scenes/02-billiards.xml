<scene>
  <description text="Balls of different masses collide; one hits a fixed ball."/>
  <duration time="0.8"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="simple" COR="0.9"/>
  <particle m="1" px="-1" py="0" vx="2" vy="0" fixed="0" radius="0.1"/>
  <particle m="3" px="0" py="0.05" vx="-1" vy="0" fixed="0" radius="0.12"/>
  <particle m="1" px="0.5" py="-0.6" vx="0" vy="0" fixed="1" radius="0.2"/>
  <particle m="1" px="0.55" py="0" vx="0" vy="-2" fixed="0" radius="0.1"/>
</scene>
