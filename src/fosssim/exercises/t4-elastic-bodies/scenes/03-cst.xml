<scene>
  <description text="A square of two constant strain triangles clamped on its left side; one triangle's rest shape differs from its scene positions."/>
  <duration time="0.5"/>
  <integrator type="symplectic-euler" dt="0.001"/>
  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="1"/>
  <particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/>
  <particle m="1" px="1" py="1" vx="0" vy="0" fixed="0"/>
  <particle m="1" px="0" py="1" vx="0" vy="0" fixed="1"/>
  <elasticbodycstforce i1="0" i2="1" i3="2" youngsmodulus="100" poissonratio="0.3"/>
  <elasticbodycstforce i1="0" i2="2" i3="3" youngsmodulus="80" poissonratio="0.25"
      xb1x="0" xb1y="0" xb2x="0.9" xb2y="1.1" xb3x="0" xb3y="1"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
