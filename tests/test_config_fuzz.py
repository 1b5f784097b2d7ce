"""Fuzz the config validation: mutated config.yaml through every route in.

Routes: (a) config.parse(dict); (b) a YAML file through config.load_workflow([file], {}) and
parse, also after random text edits of the file; (c) --config overrides, given as a dict and as
Snakemake itself parses `--config k=v`, through load_workflow([], overrides) and parse.

Invariants: nothing but ConfigError is ever raised; every ConfigError is one line that starts
with the source (config.yaml, the file, --config), then a case / section / key; an accepted
config holds only valid names and values inside the documented ranges (re-checked here from
scratch, the particle budget with its own copy of the formula), and no injected text.

    GRANMIX_FUZZ_EXAMPLES=2000   examples per test (default 100, for CI)
    GRANMIX_FUZZ_REPORT=path     write accepted/refused counts and timings (JSON) there
    GRANMIX_FUZZ_RANDOM=1        a fresh random sample (default: the same derandomized one)
"""
from __future__ import annotations

import collections
import json
import math
import os
import re
import tempfile
import time
from pathlib import Path

import jsonschema
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, note, settings, strategies as st

from granmix import config
from conftest import ROOT

EXAMPLES = int(os.environ.get("GRANMIX_FUZZ_EXAMPLES", "100"))
RANDOM = os.environ.get("GRANMIX_FUZZ_RANDOM") == "1"
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=not RANDOM, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much])

SHIPPED_FILE = ROOT / "config.yaml"
SCHEMA = jsonschema.Draft202012Validator(config.SCHEMA)
SHIPPED = config.load_raw(SHIPPED_FILE)

# --------------------------------------------------------------------------
# what the mutations draw from

INJECT = ["\nshell touch /tmp/granmix_pwned", "$(touch /tmp/granmix_pwned)", "`touch x`", "; rm -rf /",
          "{wildcards.case}", "' \"", "a b", "..", ".", "", "x\u2028y", "x\x00", "#c", "x\r\ny", "a/../b",
          "${HOME}", "4h\n", "smoke'", "%(x)s", "\t"]
WEIRD = [math.nan, math.inf, -math.inf, 0, -0.0, 1e-300, 5e-324, 1e300, 10 ** 400, -1, 2 ** 31, 2 ** 63,
         1.5, "1.0e6", "nan", "", " ", "null", "true", "0x10", [], {}, [1, 2], {"a": 1}, True, False, None]
FACTORS = [0, -1, 0.5, 0.9, 0.99, 0.999, 1.001, 1.01, 1.1, 2, 10, 1000, 1e-6]

valid_names = st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,10}", fullmatch=True)
names = st.one_of(valid_names, st.sampled_from(INJECT),
                  st.builds(lambda a, b: a + b, valid_names, st.sampled_from(INJECT)),
                  st.text(max_size=10))
keys = st.one_of(names, st.integers(-5, 50), st.none(), st.booleans(), st.floats(allow_nan=False))
scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.sampled_from(WEIRD), names,
                    st.integers(-10 ** 30, 10 ** 30))
values = st.recursive(scalars, lambda c: st.one_of(st.lists(c, max_size=3),
                                                   st.dictionaries(keys, c, max_size=3)), max_leaves=6)


def _walk(node, prefix=()):
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, prefix + (i,))


PATHS = [p for p, _ in _walk(SHIPPED) if p]
NUMERIC = [p for p, v in _walk(SHIPPED) if isinstance(v, (int, float)) and not isinstance(v, bool)]
MAPPINGS = [p for p, v in _walk(SHIPPED) if isinstance(v, dict)]
NAMED = [("cases",), ("profiles",), ("liquids",)]


def _get(d, path):
    for k in path:
        if isinstance(d, dict) and k in d:
            d = d[k]
        elif isinstance(d, list) and isinstance(k, int) and k < len(d):
            d = d[k]
        else:
            raise LookupError(path)
    return d


def _rename_key(m: dict, old, new) -> dict:
    return {(new if k == old else k): v for k, v in m.items()}


def _apply(raw: dict, op) -> None:
    kind, path, *args = op
    try:
        parent = _get(raw, path[:-1]) if path else None
    except LookupError:
        return
    last = path[-1] if path else None
    if kind == "set" and isinstance(parent, (dict, list)):
        if isinstance(parent, dict) or (isinstance(last, int) and last < len(parent)):
            parent[last] = args[0]
    elif kind == "scale":
        try:
            v = _get(raw, path)
        except LookupError:
            return
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            parent[last] = v * args[0]
    elif kind == "delete":
        if isinstance(parent, dict):
            parent.pop(last, None)
        elif isinstance(parent, list) and isinstance(last, int) and last < len(parent):
            del parent[last]
    elif kind == "nest":
        try:
            v = _get(raw, path)
        except LookupError:
            return
        parent[last] = [v] if args[0] == "list" else {args[1]: v}
    elif kind == "add":
        try:
            m = _get(raw, path)
        except LookupError:
            return
        if isinstance(m, dict):
            m[args[0]] = args[1]
    elif kind in ("rename", "rename_everywhere"):
        try:
            m = _get(raw, path)
        except LookupError:
            return
        if not isinstance(m, dict) or not m:
            return
        old = list(m)[args[0] % len(m)]
        new = args[1]
        renamed = _rename_key(m, old, new)
        if path:
            _get(raw, path[:-1])[path[-1]] = renamed
        else:
            raw.clear()
            raw.update(renamed)
        if kind == "rename_everywhere":        # follow the references, so only the name is on trial
            _rename_refs(raw, path, old, new)


def _rename_refs(raw, path, old, new) -> None:
    cases = raw.get("cases") if isinstance(raw.get("cases"), dict) else {}
    acc = raw.get("accuracy") if isinstance(raw.get("accuracy"), dict) else {}
    if path == ("cases",):
        for c in cases.values():
            if isinstance(c, dict) and c.get("dry_partner") == old:
                c["dry_partner"] = new
        for pr in acc.get("pairs") or []:
            if isinstance(pr, list):
                pr[:] = [new if p == old else p for p in pr]
    elif path == ("liquids",):
        for c in cases.values():
            if isinstance(c, dict) and c.get("liquid") == old:
                c["liquid"] = new
    elif path == ("profiles",):
        if raw.get("fidelity", "default") == old:
            raw["fidelity"] = new
        if acc.get("base") == old:
            acc["base"] = new


ops = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(PATHS), values),
    st.tuples(st.just("set"), st.sampled_from(NUMERIC), st.one_of(st.floats(-1e4, 1e4), st.integers(-10, 10 ** 8))),
    st.tuples(st.just("scale"), st.sampled_from(NUMERIC), st.sampled_from(FACTORS)),
    st.tuples(st.just("delete"), st.sampled_from(PATHS)),
    st.tuples(st.just("nest"), st.sampled_from(PATHS), st.sampled_from(["list", "dict"]), keys),
    st.tuples(st.just("add"), st.sampled_from([()] + MAPPINGS), keys, values),
    st.tuples(st.just("rename"), st.sampled_from([()] + MAPPINGS), st.integers(0, 100), keys),
    st.tuples(st.just("rename_everywhere"), st.sampled_from(NAMED), st.integers(0, 100), names),
    # benign ones too, so that accepted configs are common enough to check
    st.tuples(st.just("scale"), st.sampled_from(NUMERIC), st.sampled_from([0.95, 1.0, 1.05])),
    st.tuples(st.just("rename_everywhere"), st.sampled_from(NAMED), st.integers(0, 100), valid_names),
    st.tuples(st.just("rename_everywhere"), st.sampled_from(NAMED), st.integers(0, 100), st.integers(0, 99)),
)


@st.composite
def mutated(draw, max_ops=3):
    raw = json.loads(json.dumps(SHIPPED))            # a deep copy: the shipped file has no NaN
    applied = draw(st.lists(ops, min_size=1, max_size=max_ops))
    for op in applied:
        _apply(raw, op)
    note(f"mutations: {applied!r}")
    return raw


# --------------------------------------------------------------------------
# bookkeeping

COUNTS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
HEADS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
SECONDS: dict[str, float] = {}


@pytest.fixture(scope="module", autouse=True)
def fuzz_report():
    t0 = time.perf_counter()
    yield
    path = os.environ.get("GRANMIX_FUZZ_REPORT")
    if path:
        Path(path).write_text(json.dumps({
            "examples_per_test": EXAMPLES, "derandomized": not RANDOM,
            "seconds_total": round(time.perf_counter() - t0, 2), "seconds": SECONDS,
            "routes": {r: dict(c) for r, c in sorted(COUNTS.items())},
            "refusals_by_section": {r: dict(c.most_common()) for r, c in sorted(HEADS.items())},
        }, indent=1) + "\n")


@pytest.fixture(autouse=True)
def _timed(request):
    t0 = time.perf_counter()
    yield
    SECONDS[request.node.name] = round(time.perf_counter() - t0, 2)


# --------------------------------------------------------------------------
# the invariants

HEAD = re.compile(r"(case \S+|profile \S+|liquid \S+|cases|profiles|liquids|experiment|contact|analysis|"
                  r"guards|" + "|".join(config.STUDIES) + r"|top level|fidelity = .+|line \d+|not valid YAML|cannot read)(: |$)")
FORBIDDEN = set("\n\r\t $`'\";{}()/\\#%&|<>*?!~^=,:@[]") | {"\x00", "\u2028"}


def _refusal(route: str, err: config.ConfigError, sources) -> str:
    msg = str(err)
    assert isinstance(err, config.ConfigError)
    assert msg and "\n" not in msg and "\r" not in msg and len(msg.splitlines()) == 1, msg
    src = next((s for s in sources if msg.startswith(f"{s}: ")), None)
    assert src is not None, f"message does not start with its source {sources}: {msg}"
    rest = msg[len(src) + 2:]
    assert HEAD.match(rest), f"message does not name a case/section and key: {msg}"
    assert rest.count(": ") >= 1 or rest.startswith("fidelity = "), msg
    COUNTS[route]["refused"] += 1
    HEADS[route][HEAD.match(rest).group(1).split(" ")[0]] += 1
    return msg


def _name_ok(n, regex=r"[A-Za-z0-9_.-]+") -> None:
    assert isinstance(n, str) and re.fullmatch(regex, n) and n.strip("."), repr(n)
    assert not (set(n) & FORBIDDEN), repr(n)
    assert not any(p in n for p in INJECT if set(p) & FORBIDDEN), repr(n)


def _finite_everywhere(obj, where="cfg") -> None:
    if isinstance(obj, float):
        assert math.isfinite(obj), where
    elif isinstance(obj, dict):
        for k, v in obj.items():
            _finite_everywhere(v, f"{where}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _finite_everywhere(v, f"{where}[{i}]")
    elif hasattr(obj, "__dataclass_fields__"):
        for f in obj.__dataclass_fields__:
            _finite_everywhere(getattr(obj, f), f"{where}.{f}")


def _count(case, prof) -> float:
    """The particle count, worked out again here (scene.expected_count / radius_for_count)."""
    r = [p.radius for p in case.particles]
    slab = prof.slab_depth_in_large_d * 2 * max(r)
    vol = [4 / 3 * math.pi * x ** 3 * (1 + prof.size_spread ** 2) for x in r]
    per_r2 = sum(0.5 * prof.packing_fraction * 0.5 * math.pi * slab / v for v in vol)   # count / R_drum^2
    drum = max(prof.drum_diameter_in_large_d * max(r), math.sqrt(prof.min_particles / per_r2))
    return per_r2 * drum ** 2


def _accepted(route: str, cfg: config.Config) -> None:
    COUNTS[route]["accepted"] += 1
    _finite_everywhere(cfg)
    _name_ok(cfg.fidelity, r"[A-Za-z0-9_.+-]+")
    assert cfg.fidelity in cfg.profiles
    for n, lq in {lq.name: lq for c in cfg.cases.values() if c.liquid for lq in [c.liquid]}.items():
        _name_ok(n)
        assert 1e-4 <= lq.surface_tension <= 1.0 and 0 <= lq.viscosity <= 1e3
    assert cfg.cases
    for n, c in cfg.cases.items():
        _name_ok(n)
        assert c.name == n and cfg.sim_of[n] in cfg.cases
        for p in c.particles:
            assert 1e-5 <= p.radius <= 0.05 and 100 <= p.density <= 25_000
            assert p.contact_angle is None or 0 <= p.contact_angle < math.pi / 2
        r = sorted(p.radius for p in c.particles)
        assert r[1] / r[0] <= 20
        assert c.wet == (c.liquid is not None) == (c.dry_partner is not None)
        assert c.wet == all(p.contact_angle is not None for p in c.particles)
        if c.wet:
            _name_ok(c.dry_partner)
            partner = cfg.cases[c.dry_partner]
            assert not partner.wet
            assert [(p.radius, p.density) for p in partner.particles] == [(p.radius, p.density) for p in c.particles]
            assert c.capillary in (None, "bridge", "table")
        else:
            assert c.capillary is None
    for n, p in cfg.profiles.items():
        _name_ok(n, r"[A-Za-z0-9_.+-]+")
        assert p.name == n
        assert 6 <= p.drum_diameter_in_large_d <= 1000 and 0 <= p.min_particles <= 10 ** 7
        assert 2 * (1 + p.size_spread) <= p.slab_depth_in_large_d <= 100 and 0 <= p.size_spread <= 0.3
        assert 1e4 <= p.youngs_modulus <= 1e12 and 0 < p.timestep_fraction <= 1 and 0 < p.revolutions <= 1000
        assert 0.3 <= p.packing_fraction <= 0.64 and 0 < p.settle_s <= 100 and 1 <= p.steps_per_collision <= 1000
        assert not (p.froude is not None and p.rpm is not None)
        assert p.froude is None or 1e-5 <= p.froude <= 0.5
        assert p.rpm is None or 0.01 <= p.rpm <= 600
        if p.froude is None and p.rpm is None:
            assert 1e-5 <= cfg.experiment.froude <= 0.5
        for f in ("min_particles", "dumps_per_revolution", "seed", "mpi_ranks", "max_particles"):
            assert type(getattr(p, f)) is int, f
        assert 1 <= p.seed < 2 ** 31 and 1 <= p.mpi_ranks <= 4096 and 1 <= p.max_particles <= 10 ** 8
        assert p.capillary in ("bridge", "table") and p.cohesion_rule in config.COHESION_RULES
        assert p.contact_style in config.CONTACT_STYLES and 0 <= p.cohesion_scale <= 100
    prof = cfg.profile
    for n, c in cfg.cases.items():
        assert _count(c, prof) <= prof.max_particles * (1 + 1e-9), (n, _count(c, prof))
    e, k, a, g = cfg.experiment, cfg.contact, cfg.analysis, cfg.guards
    assert 0 < e.drum_radius <= 5.0 and 0 < e.omega <= 600 * 2 * math.pi / 60
    assert 0 <= k.poisson <= 0.49 and 0.01 <= k.restitution <= 1 and 0 <= k.friction <= 2 and 0 <= k.wall_friction <= 2
    assert 2 <= a.radial_bins <= 100 and 2 <= a.sector_bins <= 360 and a.verdict_measure.startswith("IS_")
    assert 0.001 <= g.max_overlap_fraction <= 0.5 and type(g.checks_per_revolution) is int
    for study in cfg.studies.values():
        assert study.base in cfg.profiles
        for dry, wet in study.pairs:
            assert cfg.cases[wet].dry_partner == dry


def _route(route: str, sources, fn):
    """Run one route; returns ("ok", cfg) or ("refused", message). Any other exception fails the test."""
    try:
        cfg = fn()
    except config.ConfigError as err:
        return "refused", _refusal(route, err, sources)
    _accepted(route, cfg)
    return "ok", cfg


def _dump(raw) -> str | None:
    """The config as a YAML file would hold it; None when YAML cannot write it (a 5000-digit int)."""
    try:
        return yaml.safe_dump(raw, sort_keys=False, width=10 ** 9, allow_unicode=False)
    except (ValueError, yaml.YAMLError):
        return None


_TMP = Path(tempfile.mkdtemp(prefix="granmix-fuzz-"))


def _file(text: str) -> Path:
    f = _TMP / "fuzz.yaml"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    return f


# --------------------------------------------------------------------------
# (a) parse(dict), (b) the same as a YAML file


@FUZZ
@given(mutated(), st.one_of(st.none(), st.sampled_from(["smoke", "default", "cluster", "long"]), names))
def test_parse_of_a_mutated_config(raw, fidelity):
    _route("a: parse(dict)", ["config.yaml"], lambda: config.parse(raw, fidelity))
    # what parse accepts, the JSON Schema accepts (one schema); --config fidelity=X lands in the raw config
    merged = raw if fidelity is None or not isinstance(raw, dict) else dict(raw, fidelity=fidelity)
    try:
        config.parse(merged)
    except config.ConfigError:
        return
    errors = list(SCHEMA.iter_errors(merged))
    assert not errors, errors[0].message


@FUZZ
@given(mutated())
def test_a_mutated_config_as_a_yaml_file(raw):
    outcome_a = _route("a: parse(dict)", ["config.yaml"], lambda: config.parse(raw))
    text = _dump(raw)
    assume(text is not None)
    f = _file(text)
    srcs = ["config.yaml", str(f)]
    alone = _route("b: load_workflow([file]) alone", srcs,
                   lambda: config.parse(config.load_workflow([f], {}, replace_default=True)[0]))
    _route("b: load_workflow([file]) over config.yaml", srcs + [str(SHIPPED_FILE)],
           lambda: config.parse(config.load_workflow([f], {}, default=SHIPPED_FILE)[0]))
    if repr(config.load_raw(f)) == repr(raw):     # the file holds exactly the dict: the same verdict
        assert (alone[0], alone[1] if alone[0] == "refused" else None) == \
               (outcome_a[0], outcome_a[1] if outcome_a[0] == "refused" else None)


# --------------------------------------------------------------------------
# (b) YAML syntax: random text edits of the serialized file

EDIT_CHARS = ":{}[],&*#?|-<>=!%@`'\"\t\n \\~.0123456789eE+aZ_"
SHIPPED_TEXT = yaml.safe_dump(SHIPPED, sort_keys=False, width=10 ** 9)
KEY_LINE = re.compile(r"^ *[A-Za-z0-9_][A-Za-z0-9_.-]*:( .*)?$")


@st.composite
def edited(draw):
    base = draw(st.one_of(st.just(SHIPPED_TEXT), mutated().map(_dump).filter(bool)))
    lines = base.splitlines(keepends=True)
    dup = None
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["dup", "delete", "insert", "replace", "indent", "swap"]))
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "dup":
            lines.insert(i + 1, lines[i])
        elif kind == "delete":
            del lines[i]
        elif kind == "insert":
            text = draw(st.text(alphabet=EDIT_CHARS, max_size=8))
            j = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:j] + text + lines[i][j:]
        elif kind == "replace":
            j = draw(st.integers(0, len(lines[i])))
            n = draw(st.integers(1, 4))
            lines[i] = lines[i][:j] + draw(st.text(alphabet=EDIT_CHARS, min_size=1, max_size=4)) + lines[i][j + n:]
        elif kind == "indent":
            lines[i] = draw(st.sampled_from([" ", "  ", "\t", ""])) + lines[i].lstrip(" ")
        elif kind == "swap" and len(lines) > 1:
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
    return "".join(lines)


@FUZZ
@given(edited())
def test_text_edits_of_the_yaml_file(text):
    f = _file(text)
    _route("b: edited YAML text", ["config.yaml", str(f)],
           lambda: config.parse(config.load_workflow([f], {}, replace_default=True)[0]))


@FUZZ
@given(st.sampled_from([i for i, ln in enumerate(SHIPPED_TEXT.splitlines()) if KEY_LINE.match(ln)]))
def test_a_duplicated_key_line_is_always_refused(i):
    lines = SHIPPED_TEXT.splitlines(keepends=True)
    lines.insert(i + 1, lines[i])
    f = _file("".join(lines))
    kind, msg = _route("b: duplicated key line", [str(f)],
                       lambda: config.parse(config.load_workflow([f], {}, replace_default=True)[0]))
    key = lines[i].split(":")[0].strip()
    assert kind == "refused" and msg.startswith(f"{f}: line {i + 2}: duplicate key {key!r}"), msg


# --------------------------------------------------------------------------
# (c) --config overrides

TOP = sorted(config.TOP_KEYS)
top_keys = st.one_of(st.sampled_from(TOP), st.sampled_from(["fidelty", "case", "profile", "Fidelity"]), names)


@st.composite
def override(draw):
    key = draw(top_keys)
    if key in SHIPPED and draw(st.booleans()):
        raw = draw(mutated(max_ops=2))                       # a mutated section of the shipped file
        value = raw.get(key, draw(values))
    elif key == "fidelity":
        value = draw(st.one_of(st.sampled_from(["smoke", "default", "cluster", "long"]), names, values))
    else:
        value = draw(values)
    return key, value


@FUZZ
@given(st.lists(override(), min_size=1, max_size=3))
def test_config_overrides_as_a_dict(items):
    overrides = dict(items)
    _route("c: load_workflow([], overrides)", ["config.yaml", "--config", str(SHIPPED_FILE)],
           lambda: config.parse(config.load_workflow([], overrides, default=SHIPPED_FILE)[0]))


def _flow(value) -> str:
    """A value as one writes it after `--config key=`: YAML flow style on one line."""
    if isinstance(value, str):
        return value
    text = _dump(value)
    if text is None:
        return "x"
    return yaml.safe_dump(value, default_flow_style=True, width=10 ** 9).strip().removesuffix("...").strip()


@FUZZ
@given(st.lists(st.one_of(override().map(lambda kv: f"{kv[0]}={_flow(kv[1])}"),
                          st.builds(lambda k, t: f"{k}={t}", st.sampled_from(TOP + ["fidelty"]),
                                    st.text(alphabet=EDIT_CHARS.replace("\n", ""), max_size=12))),
                min_size=1, max_size=3))
def test_config_overrides_as_snakemake_parses_them(entries):
    from snakemake.cli import parse_config as snakemake_parse_config
    note(f"--config {entries!r}")
    try:
        overrides = snakemake_parse_config(entries)          # Snakemake's own parsing of --config
    except Exception:                                    # Snakemake refuses it itself (bad key, ...)
        assume(False)
    _route("c: snakemake --config", ["config.yaml", "--config", str(SHIPPED_FILE)],
           lambda: config.parse(config.load_workflow([], overrides, default=SHIPPED_FILE)[0]))
