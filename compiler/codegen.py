"""Code generation: the folded IR becomes C++ through the Jinja templates in `templates/`.

Every expression is printed here, in Python; the templates receive finished strings and only
lay them out with loops and ifs (SymForce's rule: no physics decided inside a template).
The output is deterministic: the same scene always gives the same bytes.
"""
from __future__ import annotations

import re
from typing import Dict, List

import jinja2

from . import ir, resources
from ._version import __version__

#: The stages of a generated solver, in the order they run in a time step (one template each).
STAGES = ("particles", "neighbours", "rates", "integrate", "walls", "output")

_KERNELS = {
    "wendland_c2": ("WendlandC2", "mdsl/models/Kernel_Wendland1995.hpp", "Wendland (1995) C2"),
    "cubic_spline": ("CubicSpline", "mdsl/models/Kernel_MonaghanLattanzio1985.hpp",
                     "cubic spline, Monaghan & Lattanzio (1985)"),
}

_TERM_HEADERS = {
    "density_diffusion": "mdsl/models/DensityDiffusion_Molteni2009.hpp",
    "artificial_viscosity": "mdsl/models/ArtificialViscosity_Monaghan1992.hpp",
    "laminar_viscosity": "mdsl/models/Viscosity_Morris1997.hpp",
}

_TERM_DESCRIPTIONS = {
    "continuity": "continuity equation, drho/dt = sum_j m_j v_ij . grad W_ij (Monaghan 1992)",
    "density_diffusion": "density diffusion (Molteni & Colagrossi 2009)",
    "pressure_gradient": "symmetric pressure gradient, p_i/rho_i^2 + p_j/rho_j^2 (Monaghan 1992)",
    "artificial_viscosity": "artificial viscosity (Monaghan 1992)",
    "laminar_viscosity": "laminar viscosity (Morris, Fox & Zhu 1997)",
    "gravity": "gravity as a body acceleration",
}

AXES = ("x", "y", "z")


def cpp_number(value) -> str:
    """A C++ literal that round-trips the Python number exactly (shortest repr)."""
    if isinstance(value, bool):
        raise TypeError("booleans are not numbers here")
    if isinstance(value, int):
        return str(value)
    text = repr(float(value))
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def cpp_vector(values) -> str:
    return "Vec(" + ", ".join(cpp_number(v) for v in values) + ")"


def _comment(origin: ir.Origin) -> str:
    return f"{origin.text} (line {origin.line})" if origin.line else origin.text


def _constant_decl(c: ir.Constant) -> str:
    if c.kind == "int":
        return f"constexpr int {c.name} = {cpp_number(int(c.value))};"
    if c.kind == "vector":
        items = ", ".join(cpp_number(v) for v in c.value)
        return f"constexpr std::array<real, dim> {c.name} = {{{items}}};"
    return f"constexpr real {c.name} = {cpp_number(c.value)};"


def _source_call(src: ir.ParticleSource, dim: int) -> str:
    args = []
    for _, value in src.args:
        args.append(cpp_vector(value) if isinstance(value, tuple) else cpp_number(value))
    args.append("dx")
    if src.role == "wall":
        args.append("layers")
    args.append("points")
    template_arg = "" if src.generator == "wall_segment" else "<dim>"
    return f"mdsl::{src.generator}{template_arg}({', '.join(args)});"


def _identifier(name: str) -> str:
    """A region name used as part of a C++ name or string: the checks allow only identifiers, and
    anything else must never reach the C++ (it would be code)."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ValueError(f"region name {name!r} is not an identifier")
    return name


def _braced(values) -> str:
    return "{" + ", ".join(cpp_number(v) for v in values) + "}"


def _wall_check(check: ir.WallCheck, index: int) -> Dict[str, str]:
    """One wall's penetration test (include/mdsl/wall_penetration.hpp) as a C++ constant, the
    call that applies it, and a comment saying what it tests in the scene's numbers."""
    name = f"wall_check_{_identifier(check.region)}"
    where = _comment(check.origin)
    if isinstance(check, ir.FlatWallCheck):
        along = "{" + ", ".join(_braced(a) for a in check.along) + "}"
        decl = (f"constexpr mdsl::FlatWallCrossing<dim> {name}{{{_braced(check.corner)}, {_braced(check.away)}, "
                f"{{{along}}}, {_braced(check.lengths)}, {cpp_number(check.thickness)}}};")
        comment = (f"wall '{check.region}', {where}: flat; passed by a step that crosses the far face of "
                   f"its layers, {check.thickness:g} m beyond its surface, within the surface's extent")
    elif isinstance(check, ir.SolidBoxCheck):
        decl = (f"constexpr mdsl::SolidBoxInterior<dim> {name}{{{_braced(check.lo)}, {_braced(check.hi)}, "
                f"{_braced(check.thickness)}}};")
        comment = (f"wall '{check.region}', {where}: solid box; passed by a particle inside it deeper "
                   f"than its shell ({', '.join(f'{t:g}' for t in check.thickness)} m)")
    else:
        decl = (f"constexpr mdsl::SolidBallInterior<dim> {name}{{{_braced(check.center)}, "
                f"{cpp_number(check.inner_radius)}}};")
        comment = (f"wall '{check.region}', {where}: solid ball; passed by a particle closer than "
                   f"{check.inner_radius:g} m to its centre, beneath its shell")
    return {"decl": decl, "comment": comment, "test": f"{name}.passed(before, now)", "index": str(index)}


def _source_comment(src: ir.ParticleSource) -> str:
    what = "fluid" if src.role == "fluid" else "wall"
    return f"{what} region '{src.region}': {_comment(src.origin)}"


def context(program: ir.Program) -> Dict[str, object]:
    """Everything the templates need, as strings, lists and booleans."""
    if not program.constants:
        raise ValueError("codegen needs a folded program (run passes.fold_constants first)")
    kernel_type, kernel_header, kernel_title = _KERNELS[program.kernel]
    terms = {t.name for t in program.terms}
    headers: List[str] = ["mdsl/config.hpp", kernel_header, "mdsl/models/EOS_Tait_Monaghan1994.hpp",
                          "mdsl/models/PairApproach_Monaghan1992.hpp"]
    headers += [h for name, h in _TERM_HEADERS.items() if name in terms]
    headers += ["mdsl/neighbour_grid.hpp", "mdsl/particles.hpp", "mdsl/geometry.hpp",
                "mdsl/wall_penetration.hpp", "mdsl/solver_support.hpp"]
    walls = [_identifier(s.region) for s in program.sources if s.role == "wall"]
    axes = AXES[: program.dim]
    return {
        "name": program.name,
        "source_file": program.source_file,
        "version": __version__,
        "stages": STAGES,
        "dim": program.dim,
        "axes": AXES[: program.dim],
        "vertical": program.dim - 1,
        "headers": headers,
        "kernel_type": f"mdsl::{kernel_type}<dim>",
        "kernel_title": kernel_title,
        "term_lines": [_TERM_DESCRIPTIONS[t.name] for t in program.terms],
        "terms": sorted(terms),
        "has": {name: (name in terms) for name in _TERM_DESCRIPTIONS},
        "constants": [{"decl": _constant_decl(c), "comment": _comment(c.origin)}
                      for c in program.constants],
        "fluid_sources": [{"call": _source_call(s, program.dim), "comment": _source_comment(s)}
                          for s in program.sources if s.role == "fluid"],
        "wall_sources": [{"call": _source_call(s, program.dim), "comment": _source_comment(s)}
                         for s in program.sources if s.role == "wall"],
        # The walls by name (for the run's report) and their penetration tests, indexed by name.
        "wall_names": ", ".join(f'"{w}"' for w in walls),
        "wall_checks": [_wall_check(c, walls.index(c.region)) for c in program.wall_checks],
        "point_now": ", ".join(f"{a}[i]" for a in axes),
        "point_before": ", ".join(f"{a}[i] - dt * v{a}[i]" for a in axes),
    }


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resources.template_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


def render(program: ir.Program) -> str:
    """The whole solver as one C++ source file."""
    return environment().get_template("solver.cpp.j2").render(**context(program))


def template_files() -> List[str]:
    """Every template file, for the depfile of `mdslc --depfile`."""
    base = resources.template_dir()
    return sorted(str(p) for p in base.rglob("*.j2"))
