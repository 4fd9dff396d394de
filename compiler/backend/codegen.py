"""Code generation: the folded IR becomes C++ through the Jinja templates in `templates/`.

Every expression is printed here, in Python; the templates receive finished strings and only
lay them out with loops and ifs (SymForce's rule: no physics decided inside a template).
The output is deterministic: the same scene always gives the same bytes.

Text from the user reaches the C++ only through the printers below, never pasted raw: a string
(the scene's path) as a C++ string literal (`cpp_string_literal`), text in a comment quoted so
that no character of it can end the comment (`cpp_comment_quote`), and names only once checked
to be identifiers (`_identifier`). A path like `x";std::system("...");"` stays a path.
"""
from __future__ import annotations

import hashlib
import math
import re
from typing import Dict, List, Tuple

import jinja2

from .. import expression, ir
from ..frontend.check import parameter_rule
from ..ir import quantities
from ..models import REGISTRY
from ..models.registry import ROLES
from . import resources
from .._version import __version__

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# Characters a C++ string literal may hold as they are: printable ASCII but for '"', '\\' and
# '?' ('??/' would be a trigraph for a backslash in a compiler that still reads trigraphs).
_PLAIN = set(chr(c) for c in range(0x20, 0x7F)) - {'"', "\\", "?"}
_SHORT_ESCAPES = {"\n": "\\n", "\t": "\\t", '"': '\\"', "\\": "\\\\", "?": "\\?"}

#: The stages of a generated solver, in the order they run in a time step (one template each).
STAGES = ("particles", "neighbours", "walls", "rates", "integrate", "output")

#: Headers every solver includes, before and after the models'.
_CORE_HEADERS = ("mdsl/config.hpp", "mdsl/pair.hpp", "mdsl/sweep.hpp",
                 "mdsl/models/PairApproach_Monaghan1992.hpp")
_RUNTIME_HEADERS = ("mdsl/neighbour_grid.hpp", "mdsl/particles.hpp", "mdsl/geometry.hpp",
                    "mdsl/wall_penetration.hpp", "mdsl/solver_support.hpp", "mdsl/run_hooks.hpp")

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


def cpp_string_literal(text: str) -> str:
    """`text` as a C++ string literal holding exactly its bytes (UTF-8; a file name that was
    not UTF-8 keeps its original bytes, which Python holds as surrogate escapes).

    Anything but plain printable ASCII becomes an escape; bytes become three-digit octal escapes,
    which end after three digits (a hex escape `\\x..` would swallow the digits after it)."""
    out = ['"']
    for ch in text:
        if ch in _PLAIN:
            out.append(ch)
        elif ch in _SHORT_ESCAPES:
            out.append(_SHORT_ESCAPES[ch])
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8", "surrogateescape"))
    out.append('"')
    return "".join(out)


def cpp_comment_quote(text: str) -> str:
    """`text` in single quotes, safe inside a `//` comment: a newline, carriage return or other
    control character (which would end the comment or hide the rest of the line), a quote and a
    backslash are escaped, so nothing of `text` can leave the comment; the closing quote means
    the comment never ends in a backslash (which would continue it onto the next line)."""
    out = ["'"]
    for ch in text:
        if ch in ("'", "\\"):
            out.append("\\" + ch)
        elif ch.isprintable() and not (0xD800 <= ord(ch) <= 0xDFFF):
            out.append(ch)
        elif ch == "\n":
            out.append("\\n")
        elif ord(ch) < 0x100:
            out.append(f"\\x{ord(ch):02x}")
        else:
            out.append(f"\\u{ord(ch):04x}" if ord(ch) < 0x10000 else f"\\U{ord(ch):08x}")
    out.append("'")
    return "".join(out)


def _identifier(name: str, what: str) -> str:
    """A name that reaches C++ code or comments unquoted: check.py allows only identifiers, and
    this refuses (as a bug) anything else that got this far."""
    if not _IDENTIFIER.match(name):
        raise ValueError(f"{what} {name!r} is not an identifier; check.py should have refused it")
    return name


def _comment_text(text: str) -> str:
    """Text built by mdslc for a comment (origins, descriptions): only printable ASCII, which
    the scene's checked names and numbers are; anything else would be a bug upstream."""
    if not all(" " <= ch <= "~" for ch in text) or text.endswith("\\"):
        raise ValueError(f"comment text {text!r} is not plain printable ASCII")
    return text


def cpp_vector(values) -> str:
    return "Vec(" + ", ".join(cpp_number(v) for v in values) + ")"


def _comment(origin: ir.Origin) -> str:
    return _comment_text(f"{origin.text} (line {origin.line})" if origin.line else origin.text)


def _cpp_type(kind: str) -> str:
    return {"int": "int", "vector": "std::array<real, dim>"}.get(kind, "real")


#: The C++ names of the range rules of frontend/check.py (include/mdsl/run_parameters.hpp).
_RUN_RULES = ("positive", "nonnegative", "courant", "at_least_one", "count")
#: Attributes every HDF5 snapshot has already (a run-time parameter is written beside them).
_SNAPSHOT_ATTRIBUTES = ("time", "step", "dim")


def _run_parameters(program: ir.Program) -> Dict[str, object]:
    """The run-time parameters (\\runtime) as C++: the struct of their values with the scene's as
    defaults, the table the solver's --set checks them against (include/mdsl/run_parameters.hpp),
    and the members of RunModels: each constant computed from them, in the order of the folded
    constants (each after what it reads), then the models built from them (_models)."""
    if not program.runtime:
        return {"run_parameters": [], "run_constants": [], "run_arg": "", "run_param": "",
                "ev_run_arg": ""}
    constants = {c.name: c for c in program.constants}
    params = []
    for index, (name, line) in enumerate(program.runtime):
        name = _identifier(name, "parameter name")
        if name in _SNAPSHOT_ATTRIBUTES:
            raise ValueError(f"a run-time parameter may not be named {name!r}")
        c = constants[name]
        rule, requirement = parameter_rule(name)
        assert rule in _RUN_RULES, rule
        where = _comment(c.origin)
        params.append({
            "decl": f"{_cpp_type(c.kind)} {name} = {cpp_number(c.value)};",
            "comment": _comment_text(f"{where}; run time: \\runtime{{{name}}} (line {line})"),
            "spec": (f"{{{cpp_string_literal(name)}, mdsl::RunRule::{rule}, {cpp_string_literal(requirement)}, "
                     f"{cpp_number(float(c.value))}, {cpp_string_literal(where)}}}"),
            "read": f"p.{name} = static_cast<{_cpp_type(c.kind)}>(values[{index}]);",
        })
    members = []
    for c in program.constants:
        if not c.runtime:
            continue
        if c.runtime == c.name:    # the parameter itself
            members.append({"decl": f"{_cpp_type(c.kind)} {c.name} = parameters.{c.name};",
                            "comment": _comment_text(f"the run's value (--set {c.name}=VALUE); scene: "
                                                     + _comment(c.origin))})
        else:
            members.append({"decl": f"{_cpp_type(c.kind)} {c.name} = {c.runtime};",
                            "comment": _comment(c.origin)})
    return {"run_parameters": params, "run_constants": members, "run_arg": ", run",
            "run_param": ", const RunModels& run", "ev_run_arg": ", ev.run"}


def _constant_decl(c: ir.Constant) -> str:
    if c.kind == "int":
        return f"constexpr int {c.name} = {cpp_number(int(c.value))};"
    if c.kind == "vector":
        items = ", ".join(cpp_number(v) for v in c.value)
        return f"constexpr std::array<real, dim> {c.name} = {{{items}}};"
    return f"constexpr real {c.name} = {cpp_number(c.value)};"


def _points_table(src: ir.ParticleSource) -> str:
    """Explicit positions (the `points` source of mechanics_dsl.codegen.CppGenerator): a table of
    doubles, exact to the last bit, appended in order."""
    (key, pts), = src.args
    rows = ",\n".join("        {" + ", ".join(cpp_number(float(x)) for x in p) + "}" for p in pts)
    return ("{\n"
            f"        static constexpr double table[{len(pts)}][dim] = {{\n{rows}}};\n"
            "        for (const auto& row : table) {\n"
            "            Vec p;\n"
            "            for (int d = 0; d < dim; ++d) p[d] = real(row[d]);\n"
            "            points.push_back(p);\n"
            "        }\n"
            "    }")


def _source_call(src: ir.ParticleSource, dim: int) -> str:
    if src.generator == "points":
        return _points_table(src)
    args = []
    for key, value in src.args:
        if key == "periodic":      # wall_flat_box_periodic's axes
            args.append("std::array<bool, dim>{" + ", ".join("true" if p else "false" for p in value) + "}")
            continue
        args.append(cpp_vector(value) if isinstance(value, tuple) else cpp_number(value))
    args.append("dx")
    if src.role == "wall":
        args.append("layers")
    args.append("points")
    template_arg = "" if src.generator == "wall_segment" else "<dim>"
    return f"mdsl::{src.generator}{template_arg}({', '.join(args)});"


def _braced(values) -> str:
    return "{" + ", ".join(cpp_number(v) for v in values) + "}"


def _wall_check(check: ir.WallCheck, index: int) -> Dict[str, str]:
    """One wall's penetration test (include/mdsl/wall_penetration.hpp) as a C++ constant, the
    call that applies it, and a comment saying what it tests in the scene's numbers."""
    name = f"wall_check_{_identifier(check.region, 'region name')}"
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
    return {"decl": decl, "comment": _comment_text(comment), "test": f"{name}.passed(before, now)",
            "index": str(index)}


def _model_arg(name: str, constants: Dict[str, ir.Constant], fields: Dict[str, int],
               instances=frozenset()) -> str:
    """A model constructor's argument: a constant by name, a field's first index
    ("field_<name>"), a piece declared before (the kernel), or 'x?', which may be missing (then:
    no limit)."""
    if name.endswith("?"):
        return name[:-1] if name[:-1] in constants else "mdsl::no_limit"
    if name not in constants and name not in fields and name not in instances:
        raise ValueError(f"a model needs the constant {name!r}, which the program does not have")
    return name


def _field_layout(chosen, dim: int) -> Dict[str, int]:
    """The first index of each model field in Particles::fields, in the order of the models."""
    sizes = {"1": 1, "dim": dim, "dim*dim": dim * dim}
    layout: Dict[str, int] = {}
    for model in chosen:
        for f in model.fields:
            key = f"field_{f.name}"
            if key not in layout:
                layout[key] = sum(sizes[g.components] for m in chosen for g in m.fields
                                  if f"field_{g.name}" in layout)
    return layout


#: Roles whose pieces run a sweep of their own (codegen lists their instances, not pair calls).
_SWEEP_ROLES = ("gather_density", "gather_force", "after_step", "shift")


def _call(piece, prefix: str = "") -> str:
    args = "".join(f", {a}" for a in piece.call_args)
    return f"{prefix}{piece.instance}.pair(p, s{args});"


#: Where the sweeps reach a model built from run-time parameters (RunModels, see _run_models):
#: the rows through their PairSource, the rates functions through their argument `run`, the
#: step through its Evaluator.
_RUN_PREFIX = {"rows": "source.run.", "rates": "run.", "step": "ev.run.", "main": "run."}
#: Pieces the templates name directly; those that may be built from run-time parameters have a
#: reference of their own in the context (integrator_*, time_step_*).
_LITERAL_PIECES = ("kernel", "eos", "walls")


def _runtime_pieces(chosen, runtime_constants) -> set:
    """The instances built from a run-time constant (or from such an instance), in order."""
    out: set = set()
    for model in chosen:
        for piece in model.pieces:
            names = [a.rstrip("?") for a in piece.args] + [n for n, _ in piece.wrap]
            if any(n in runtime_constants or n in out for n in names):
                out.add(piece.instance)
    bad = out & set(_LITERAL_PIECES)
    if bad:
        raise ValueError(f"{sorted(bad)} would be built from a run-time parameter, which the templates "
                         "do not allow (the parameter's Param.fixed should say why)")
    return out


def _models(program: ir.Program) -> Dict[str, object]:
    """The chosen models as C++: headers, declarations, the fields of their gather sweeps, and
    the pair calls of each sweep's rows, in the order of the families (models/registry.py).
    Every line comes from the registry."""
    constants = {c.name: c for c in program.constants}
    chosen = [REGISTRY.get(m.family, m.name) for m in program.models]
    runtime_constants = {c.name for c in program.constants if c.runtime}
    run_pieces = _runtime_pieces(chosen, runtime_constants)

    def ref(instance: str, where: str) -> str:
        return (_RUN_PREFIX[where] if instance in run_pieces else "") + instance

    density = REGISTRY.get("density", program.model("density").name)
    fmt = {"dim": "dim", "integrate_density": "true" if density.integrates_density else "false"}
    fields = _field_layout(chosen, program.dim)
    sizes = {"1": 1, "dim": program.dim, "dim*dim": program.dim * program.dim}
    n_fields = sum(sizes[f.components] for m in chosen for f in m.fields)
    headers: List[str] = list(_CORE_HEADERS)
    declarations, run_declarations, roles = [], [], {role: [] for role in ROLES}
    instances = set()
    for model in chosen:
        for h in (model.header,) + model.extra_headers:
            if h not in headers:
                headers.append(h)
        for piece in model.pieces:
            if piece.role in ("after_step", "shift"):
                roles[piece.role].append(ref(piece.instance, "step"))
            elif piece.role in _SWEEP_ROLES:
                roles[piece.role].append(ref(piece.instance, "rates"))
            else:
                roles[piece.role].append(_call(piece, _RUN_PREFIX["rows"] if piece.instance in run_pieces else ""))
            if piece.instance in instances:
                continue    # a piece two models share (the continuity term)
            args = ", ".join(_model_arg(a, constants, fields, instances) for a in piece.args)
            if piece.instance in run_pieces:   # a run-time count: to an int or real member alike
                args = ", ".join(f"mdsl::RunCount{{{a}}}" if a in runtime_constants and constants[a].kind == "int"
                                 else _model_arg(a, constants, fields, instances) for a in piece.args)
            instances.add(piece.instance)
            cpp_type = piece.cpp_type.format(**fmt)
            init = "{" + args + "}"
            for name, template in piece.wrap:     # optional terms, where the scene has them
                if name in constants:
                    cpp_type, init = template.format(type=cpp_type), f"{{{init}, {name}}}"
            comment = _comment_text(f"{model.family} model '{model.name}': {model.title}")
            if piece.instance in run_pieces:    # built in RunModels, from the run-time values
                run_declarations.append({"decl": f"{cpp_type} {piece.instance}{init};", "comment": comment})
            else:
                declarations.append({"decl": f"constexpr {cpp_type} {piece.instance}{init};", "comment": comment})
    wall = REGISTRY.get("wall", program.model("wall").name)
    # The wall rows' density terms: the wall model's, or, where the density is not integrated,
    # the density model's (the wall model's continuity would have no rho to integrate).
    wall_terms = wall.wall_terms if density.integrates_density else density.wall_terms_instead
    missing = [w for w in wall_terms if w not in instances]
    if missing:
        raise ValueError(f"wall model {wall.name} calls {missing}, which no chosen model declares")
    headers += [h for h in _RUNTIME_HEADERS if h not in headers]
    update = ""
    if wall.wall_update:
        args = ", ".join(a if a in ("grid", "particles", "support2") else
                         ("run." if a in runtime_constants else "") + _model_arg(a, constants, fields, instances)
                         for a in wall.wall_update)
        update = f"walls.update({args});"
    return {
        "headers": headers,
        "model_decls": declarations,
        "run_model_decls": run_declarations,
        # The pieces the templates name, where they are (a constexpr, or RunModels' member).
        "integrator_step": ref("integrator", "step"),
        "integrator_main": ref("integrator", "main"),
        "time_step_step": ref("time_step", "step"),
        "time_step_main": ref("time_step", "main"),
        "model_lines": [_comment_text(f"{m.family}: {m.name} - {m.title}") for m in chosen],
        "papers": [_comment_text(f"{m.name}: {m.paper}") for m in chosen],
        "fields": [{"decl": f"constexpr int {name} = {index};"} for name, index in fields.items()],
        "n_fields": n_fields,
        "gather_density": list(dict.fromkeys(roles["gather_density"])),
        "gather_force": list(dict.fromkeys(roles["gather_force"])),
        "fluid_density_calls": list(dict.fromkeys(roles["fluid_density"])),
        "wall_density_calls": [f"{w}.pair(p, s);" for w in wall_terms],
        "fluid_force_calls": list(dict.fromkeys(roles["fluid_force"])),
        # The wall model (models/wall.py): its particles in the SPH sums or not (then its force is
        # their only term), the state it sets before each force evaluation, the velocity they show
        # the viscous terms, the start balance of dynamic boundary particles.
        "walls_in_sums": wall.walls_in_sums,
        "wall_force_calls": list(dict.fromkeys(roles["wall_force"])),
        "wall_update": update,
        "viscous_velocity": wall.viscous_velocity,
        "wall_balance": wall.balances,
        "wall_images": wall.wall_images,
        "after_step": list(dict.fromkeys(roles["after_step"])),
        "integrate_density": density.integrates_density,
        "shifts": list(dict.fromkeys(roles["shift"])),
        # The pair values beyond F that some chosen model reads (models/registry.py, pair_reads).
        "pair_reads": sorted({q for m in chosen for q in m.pair_reads}),
    }


def _wall_surface(surface: ir.WallSurface) -> Dict[str, str]:
    """A wall's surface as a constexpr object of include/mdsl/wall_mirror.hpp."""
    name = f"surface_{_identifier(surface.region, 'region name')}"
    a = dict(surface.args)
    if surface.kind == "flat":
        along = "{" + ", ".join(_braced(v) for v in a["along"]) + "}"
        decl = (f"constexpr mdsl::FlatSurface<dim> {name}{{{_braced(a['corner'])}, {{{along}}}, "
                f"{_braced(a['lengths'])}}};")
    elif surface.kind == "box":
        decl = f"constexpr mdsl::BoxSurface<dim> {name}{{{_braced(a['lo'])}, {_braced(a['hi'])}}};"
    else:
        decl = (f"constexpr mdsl::BallSurface<dim> {name}{{{_braced(a['center'])}, "
                f"{cpp_number(a['radius'])}}};")
    return {"decl": decl, "name": name,
            "comment": _comment_text(f"wall '{surface.region}': its surface as written ({surface.kind})")}


def _source_comment(src: ir.ParticleSource) -> str:
    what = "fluid" if src.role == "fluid" else "wall"
    return _comment_text(f"{what} region '{_identifier(src.region, 'region name')}': "
                         f"{_comment(src.origin)}")


CELL_INDEXES = ("auto", "dense", "hashed")


def cell_index(program: ir.Program, requested: str = "auto") -> str:
    """'dense' or 'hashed': what `requested` names, or for 'auto' the measured rule
    (quantities.hashed_cell_index)."""
    if requested not in CELL_INDEXES:
        raise ValueError(f"cell index must be one of {', '.join(CELL_INDEXES)}, got {requested!r}")
    if requested != "auto":
        return requested
    return "hashed" if quantities.hashed_cell_index(program) else "dense"


#: The pair loops mdslc can emit (`--pairs`): SIMD lanes in float on cell-relative positions,
#: lanes in double, or the scalar loop only. The number is the solver's MDSL_PAIRS.
PAIR_LOOPS = {"float": 1, "double": 2, "scalar": 0}
DEFAULT_PAIR_LOOP = "float"

#: In lanes Fourtakas' hydrostatic density difference takes the Tait inverse's fifth-order series
#: only (include/mdsl/models/EOS_Tait_Monaghan1994.hpp, density_offset), in x = g r_ij / c0^2 up to
#: g 2h / c0^2. Below this bound the first term left out (a_6 x^6, |a_6| = 1989 for gamma = 7) is
#: under 1e-10 of the sum; the scalar loop switches to the exact inverse beyond 5e-4.
_TAIT_SERIES_BOUND = 2e-3


def pair_loop(program: ir.Program, requested: str = DEFAULT_PAIR_LOOP) -> Tuple[str, str]:
    """The pair loop the solver gets by default ("float", "double" or "scalar") and why, for its
    header. Lanes need every chosen model's lane form (registry `lanes`) and constants known when
    mdslc runs (no \\runtime)."""
    if requested not in PAIR_LOOPS:
        raise ValueError(f"unknown pair loop {requested!r}; expected one of {sorted(PAIR_LOOPS)}")
    if requested == "scalar":
        return "scalar", "scalar (mdslc --pairs scalar)"
    chosen = [REGISTRY.get(m.family, m.name) for m in program.models]
    without = [f"{m.family} {m.name}" for m in chosen if not m.lanes]
    if without:
        verb = "has" if len(without) == 1 else "have"
        return "scalar", f"scalar ({', '.join(without)} {verb} no SIMD lane form yet)"
    if program.runtime:
        return "scalar", "scalar (a \\runtime parameter: the lanes take their constants from mdslc)"
    names = {c.name: c.value for c in program.constants}
    if program.model("density").name == "fourtakas2019" and program.model("eos").name == "tait":
        g = math.sqrt(sum(float(x) ** 2 for x in names.get("gravity", ()) or ()))
        x = g * float(names["support"]) / float(names["c0"]) ** 2
        if x >= _TAIT_SERIES_BOUND:
            return "scalar", (f"scalar (g 2h / c0^2 = {x:.2g} is beyond the series the lanes take for "
                              f"Fourtakas' hydrostatic density, {_TAIT_SERIES_BOUND:g})")
    not_float = [f"{m.family} {m.name}" for m in chosen if not m.lanes_float]
    if requested == "float" and not_float:
        return "double", (f"SIMD lanes in double (MDSL_PAIRS=2: 8 doubles at a time with AVX-512, fewer "
                          f"with narrower vectors; {', '.join(not_float)} sums rho itself, which float "
                          "would keep to 1e-7 only); -DMDSL_PAIRS=0 builds the scalar loop")
    width = "16 floats" if requested == "float" else "8 doubles"
    return requested, (f"SIMD lanes in {requested} (MDSL_PAIRS={PAIR_LOOPS[requested]}: {width} at a time "
                       "with AVX-512, fewer with narrower vectors), positions relative to each cell; "
                       "-DMDSL_PAIRS=0 builds the scalar loop")


def context(program: ir.Program, cell_index_requested: str = "auto",
            pairs_requested: str = DEFAULT_PAIR_LOOP) -> Dict[str, object]:
    """Everything the templates need, as strings, lists and booleans."""
    if not program.constants:
        raise ValueError("codegen needs a folded program (run passes.fold_constants first)")
    name = _identifier(program.name, "system name")
    walls = [_identifier(s.region, "region name") for s in program.sources if s.role == "wall"]
    axes = AXES[: program.dim]
    out = {
        "name": name,
        "source_file_literal": cpp_string_literal(program.source_file),
        "source_file_comment": cpp_comment_quote(program.source_file),
        "summary_lines": [_comment_text(line) for line in summary_lines(program)],
        "version": __version__,
        "fingerprint": FINGERPRINT_PLACEHOLDER,
        "stages": STAGES,
        "dim": program.dim,
        "axes": axes,
        "vertical": program.dim - 1,
        **_models(program),
        "has_gravity": program.has_gravity,
        "has_body_force": program.has_body_force,
        # Periodic axes: the grid's flags ("" where none is, so the code is that of before).
        "periodic_flags": ("{" + ", ".join("true" if p else "false" for p in program.periodic) + "}"
                           if program.is_periodic else ""),
        "cell_index": cell_index(program, cell_index_requested),
        # A fixed time step: the solver compares each step with the CFL limit it measures.
        "fixed_step": REGISTRY.get("timestep", program.model("timestep").name).fixed_step,
        "has_walls": bool(walls),
        "constants": [{"decl": _constant_decl(c), "comment": _comment(c.origin)}
                      for c in program.constants if not c.runtime],
        **_run_parameters(program),
        "fluid_sources": [{"call": _source_call(s, program.dim), "comment": _source_comment(s)}
                          for s in program.sources if s.role == "fluid"],
        "wall_sources": [{"call": _source_call(s, program.dim), "comment": _source_comment(s)}
                         for s in program.sources
                         if s.role == "wall" and program.motion_of(s.region) is None],
        # The walls by name (for the run's report) and their penetration tests, indexed by name.
        "wall_names": ", ".join(f'"{w}"' for w in walls),
        "wall_checks": [_moving_check(program, _wall_check(c, walls.index(c.region)), c.region)
                        for c in program.wall_checks],
        "wall_surfaces": [_wall_surface(w) for w in program.wall_surfaces],
        "static_surfaces": [_wall_surface(w)["name"] for w in program.wall_surfaces
                            if program.motion_of(w.region) is None],
        "moving_walls": _moving_walls(program),
        **_initial_fields(program),
    }
    loop, why = pair_loop(program, pairs_requested)
    out["lanes"] = loop != "scalar"
    out["pairs_default"] = PAIR_LOOPS[loop]
    out["pairs_line"] = _comment_text(why)
    if program.motions:
        out["headers"] = out["headers"] + ["mdsl/wall_motion.hpp"]
    if program.runtime:
        out["headers"] = out["headers"] + ["mdsl/run_parameters.hpp"]
    # Gravity: a constexpr, or RunModels' (\\runtime{g}), as the rows, the start and main reach it.
    run_gravity = any(c.name == "gravity" and c.runtime for c in program.constants)
    out["gravity_rows"] = "source.run.gravity" if run_gravity else "gravity"
    out["gravity_main"] = "run.gravity" if run_gravity else "gravity"
    # The hydrostatic start reads gravity only with an integrated density.
    start_run = run_gravity and out["integrate_density"]
    out["gravity_start"] = "run.gravity" if start_run else "gravity"
    out["start_run_param"] = ", const RunModels& run" if start_run else ""
    out["start_run_arg"] = ", run" if start_run else ""
    out["make_particles_params"] = ", ".join(
        (["MovingWalls& moving"] if out["moving_walls"] else []) + (["const RunModels& run"] if start_run else []))
    out["make_particles_args"] = ", ".join((["moving"] if out["moving_walls"] else []) + (["run"] if start_run else []))
    return out


_CPP_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2}


def cpp_expression(node, parent: int = 0) -> str:
    """An expression of the position (compiler/expression.py) as C++ in double precision: the
    coordinates are the doubles x, y, z of the function it sits in, `^` is std::pow, and the
    parentheses keep the tree's order of evaluation (a + (b + c) stays so: rounding)."""
    if isinstance(node, expression.Number):
        return cpp_number(float(node.value))
    if isinstance(node, expression.Name):
        if node.name in expression.CONSTANTS:
            return cpp_number(expression.CONSTANTS[node.name])
        return _identifier(node.name, "coordinate")
    if isinstance(node, expression.Call):
        return f"{expression.FUNCTIONS[node.function]}({cpp_expression(node.arg)})"
    if isinstance(node, expression.Unary):
        out = "-" + cpp_expression(node.arg, 3)      # never '--': a unary operand is parenthesised
        return f"({out})" if parent >= 3 else out
    if node.op == "^":
        return f"std::pow({cpp_expression(node.left)}, {cpp_expression(node.right)})"
    p = _CPP_PRECEDENCE[node.op]
    out = f"{cpp_expression(node.left, p)} {node.op} {cpp_expression(node.right, p + 1)}"
    return f"({out})" if p < parent else out


def _initial_fields(program: ir.Program) -> Dict[str, object]:
    """The fluid's initial velocity and pressure (\\velocity, \\pressure) as the bodies of two
    functions of the position, evaluated once per fluid particle by make_particles; empty where
    the scene has neither (the solver is then that of before, byte for byte)."""
    out: Dict[str, object] = {"initial_velocity": None, "initial_pressure": None}
    for f in program.initial_fields:
        used = {n.name for c in f.components for n in expression.names(c)
                if n.name in expression.AXES}
        coordinates = [f"const double {a} = static_cast<double>(p[{d}]);"
                       for d, a in enumerate(AXES[:program.dim]) if a in used]
        comments = [_comment_text(f"\\{f.quantity} (line {f.origin.line}), evaluated once per fluid "
                                  "particle at its start position:")]
        comments += [_comment_text(f"  {label} = {expression.text(c)}")
                     for label, c in zip(("u", "v", "w") if f.quantity == "velocity" else ("p",),
                                         f.components)]
        out[f"initial_{f.quantity}"] = {
            "comments": comments,
            "coordinates": coordinates,
            "unused": not coordinates,
            "components": [cpp_expression(c) for c in f.components],
        }
    return out


_MOTION_TYPES = {"slide": "SlideMotion", "translate": "TranslateMotion", "sine": "SineMotion"}


def describe_motion(m: ir.WallMotion) -> str:
    """A motion in words, for the generated code's comments and the summary."""
    if m.law == "slide":
        return f"slides at {_point(m.velocity)} m/s, its particles in place"
    if m.law == "translate":
        return f"moves at {_point(m.velocity)} m/s from t = {m.start:g} s"
    return f"moves by {_point(m.amplitude)} m * sin(2 pi t / {m.period:g} s)"


def _point(v) -> str:
    return "(" + ", ".join(f"{c:g}" for c in v) + ")"


def _moving_check(program: ir.Program, check: Dict[str, str], region: str) -> Dict[str, str]:
    """A wall-crossing test of a wall whose particles move: the test of its start geometry, with
    the particle's step seen from the wall (MovingWall::seen_before, seen_now)."""
    m = program.motion_of(region)
    if m is None or not m.moves_particles:
        return check
    wall = f"moving.{_identifier(region, 'region name')}"
    name = check["test"].split(".passed(")[0]
    return {**check, "test": f"{name}.passed({wall}.seen_before(before), {wall}.seen_now(now))",
            "comment": _comment_text(check["comment"] + "; it moves with the wall (\\motion)")}


def _moving_walls(program: ir.Program) -> List[Dict[str, str]]:
    """Each moving wall's generator call, its motion (include/mdsl/wall_motion.hpp) as a constant
    and the object that holds its particles' ids and start positions."""
    out = []
    for s in program.sources:
        m = program.motion_of(s.region)
        if s.role != "wall" or m is None:
            continue
        name = _identifier(s.region, "region name")
        cpp_type = f"mdsl::{_MOTION_TYPES[m.law]}<dim>"
        if m.law == "sine":
            init = f"{_braced(m.amplitude)}, {cpp_number(float(m.period))}"
        elif m.law == "translate":
            init = f"{_braced(m.velocity)}, {cpp_number(float(m.start))}"
        else:
            init = _braced(m.velocity)
        out.append({
            "call": _source_call(s, program.dim), "comment": _source_comment(s),
            "motion_decl": f"constexpr {cpp_type} motion_{name}{{{init}}};",
            "motion_comment": _comment_text(f"wall '{name}', {_comment(m.origin)}: {describe_motion(m)}"),
            "wall_decl": f"mdsl::MovingWall<dim, {cpp_type}> {name}{{motion_{name}}};",
            "instance": f"moving.{name}",
            "surface": f"surface_{name}",
        })
    return out


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resources.template_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


# Where the generated file names itself: replaced by the SHA-256 of the file as rendered with this
# text in its place, so that the solver knows its own build (the scene, mdsl's version and the
# compiler's options all change the text) and refuses a checkpoint of another one.
FINGERPRINT_PLACEHOLDER = "@MDSL_FINGERPRINT@"


def render(program: ir.Program, cell_index_requested: str = "auto", pairs_requested: str = DEFAULT_PAIR_LOOP) -> str:
    """The whole solver as one C++ source file."""
    text = environment().get_template("solver.cpp.j2").render(**context(program, cell_index_requested, pairs_requested))
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return text.replace(FINGERPRINT_PLACEHOLDER, digest)


def template_files() -> List[str]:
    """Every template file, for the depfile of `mdslc --depfile`."""
    base = resources.template_dir()
    return sorted(str(p) for p in base.rglob("*.j2"))


def _count(n: float) -> str:
    """1234567 -> '1 234 567' (a thin-space-free thousands separator every reader parses)."""
    return f"{n:,.0f}".replace(",", " ") if math.isfinite(n) else str(n)


def summary_lines(program: ir.Program) -> List[str]:
    """What the solver will hold and do, one line each (for `mdslc -v` and the generated
    header), from `passes.count_particles`."""
    s = program.sizes
    if s is None:
        return []
    walls = sum(n for _, n in s.wall_particles)
    n_walls = len(s.wall_particles)
    if n_walls == 0:
        walls_text = ", no walls"
    elif n_walls == 1:
        walls_text = f" + {_count(walls)} wall ({program.layers} layers)"
    else:
        walls_text = (f" + at most {_count(walls)} wall ({n_walls} walls, {program.layers} layers;"
                      " where walls meet, particles closer than dx/2 are merged)")
    lines = [f"particles: {_count(s.fluid_particles)} fluid{walls_text}",
             f"neighbour grid: {' x '.join(_count(c) for c in s.cells)} = {_count(s.n_cells)} "
             f"cells of side {program.constant('support').value:g} m (the kernel support) or a "
             "little more",
             f"time: at least {_count(s.steps)} steps to t = {program.end_time:g} s, "
             f"{_count(s.snapshots)} snapshots"]
    for m in program.motions:
        lines.append(f"moving wall '{m.region}' ({m.kind}): {describe_motion(m)}"
                     + ("; its wall-crossing test moves with it" if m.moves_particles else ""))
    return lines
