import fosssim


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    raise NotImplementedError("fill in explicit_euler")
