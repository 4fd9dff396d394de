"""mechanics_dsl: the Python workflow of the MechanicsDSL page, on the mdsl compiler.

    from mechanics_dsl import PhysicsCompiler
    compiler = PhysicsCompiler()
    result = compiler.compile_dsl(source)          # {'success': True, ...} or the diagnostics
    solution = compiler.simulate_sph(t_span=(0, 2.0), dt=0.0001)   # in-process (pybind11)
    compiler.export_particles('dam_break.csv')     # t,id,x,y,rho

The names are those of the page (`../shared/seed/`); the work is mdsl's: the scene is compiled by
`mdsl` (parser, checks, IR, the generated C++), and the solver runs in this process as a pybind11
module built from the generated code (docs/python.md).
"""
from ._compiler import MechanicsDSLError, PhysicsCompiler

__all__ = ["PhysicsCompiler", "MechanicsDSLError"]
