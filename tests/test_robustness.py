"""Bounded fuzzing of the Python API (issue 7, part 3), with hypothesis.

Random dicts and TOML texts go into ``Spacecraft.from_dict`` and ``loads``;
random arguments into ``modal_model``, ``lagrange_model``, ``classify``,
``reduce``, ``portrait``, ``simulate`` and the transfer-function functions. The
rules:

- only :mod:`flexcraft.errors` classes may escape (and ``FileNotFoundError``
  for a missing file); a ``PanicException`` (a ``BaseException``, so that
  ``except Exception`` misses it) or any builtin error fails the test;
- a returned result holds no NaN in any of its arrays (documented NaN
  placeholders excepted, see :data:`NAN_ALLOWED`).

Seeds are derandomized and example counts small, so the run is bounded and
reproducible in CI.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import pathlib

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexcraft
from craft import hinged_panel, hub, mixed, platform
from flexcraft import Spacecraft, errors
from flexcraft.control import PD, PWPF, OpenLoop, Relay

FUZZ = settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: Result fields that are NaN by contract: the MAC at a line's first point, the
#: settling time of a closed-loop run still outside its band at t_end.
NAN_ALLOWED = {"mac", "settling_time"}

HOSTILE = [
    math.nan, math.inf, -math.inf, 0, -0.0, -1, -3.5, 1e300, -1e300, 1e-300, 10**400, True, None, "x", "1",
    [], [1.0, 2.0], [[1.0]], {}, {"a": 1}, np.float32(2.5), np.int64(3), np.array([np.nan]), complex(1, 1),
]


def hostile():
    return st.one_of(
        st.sampled_from(HOSTILE),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-(10**30), max_value=10**30),
        st.text(max_size=5),
    )


# -- the rules -------------------------------------------------------------------------


def arrays_of(result, seen=None):
    """Every (name, ndarray) reachable from a result's fields."""
    seen = set() if seen is None else seen
    if id(result) in seen:
        return
    seen.add(id(result))
    if isinstance(result, np.ndarray):
        yield "", result
    elif dataclasses.is_dataclass(result) and not isinstance(result, type):
        for f in dataclasses.fields(result):
            for name, arr in arrays_of(getattr(result, f.name), seen):
                yield f.name if not name else f"{f.name}.{name}", arr
    elif isinstance(result, dict):
        for key, value in result.items():
            for name, arr in arrays_of(value, seen):
                yield str(key) if not name else f"{key}.{name}", arr
    elif isinstance(result, (tuple, list)):
        for value in result:
            yield from arrays_of(value, seen)
    elif isinstance(result, float):
        yield "", np.array(result)


def check_no_nan(result):
    for name, arr in arrays_of(result):
        if arr.dtype.kind in "fc" and name.split(".")[-1] not in NAN_ALLOWED:
            assert not np.isnan(arr).any(), f"NaN in {name} of {type(result).__name__}"


def call(fn, *args, nan_check=True, **kwargs):
    """Run fn; return its result (checked for NaN), or None after a flexcraft error."""
    try:
        result = fn(*args, **kwargs)
    except (errors.FlexcraftError, FileNotFoundError) as err:
        assert str(err), f"{type(err).__name__} without a message"
        return None
    except BaseException as err:  # PanicException, TypeError, ZeroDivisionError, ...
        if isinstance(err, KeyboardInterrupt):
            raise
        pytest.fail(f"{fn.__name__} let {type(err).__module__}.{type(err).__name__} escape: {err}")
    if nan_check:
        check_no_nan(result)
    return result


# -- spacecraft dicts and files -----------------------------------------------------------


def leaves(doc, prefix=()):
    """Paths of every value (tables, lists and scalars) in a file dict."""
    yield prefix
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from leaves(value, prefix + (key,))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            yield from leaves(value, prefix + (i,))


def mutate(doc, path, action, value):
    out = copy.deepcopy(doc)
    if not path:
        return value if action == "replace" else out
    parent = out
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    if action == "replace":
        parent[last] = value
    elif action == "delete":
        del parent[last]
    elif action == "add" and isinstance(parent[last], dict):
        parent[last][str(value)[:8] or "key"] = 1.0
    elif action == "scale" and isinstance(parent[last], (int, float)) and not isinstance(parent[last], bool):
        factor = value if isinstance(value, (int, float)) and not isinstance(value, bool) else 1e12
        try:
            parent[last] = parent[last] * factor
        except OverflowError:  # a float times an integer beyond the float range: ±inf (0 stays 0)
            parent[last] = parent[last] * (math.inf if factor > 0 else -math.inf) if parent[last] else 0.0
    return out


BASES = [mixed("free"), mixed("locked"), {"hub": hub(), "hinged_panel": [hinged_panel()]}]


@st.composite
def mutated_docs(draw):
    doc = draw(st.sampled_from(BASES))
    for _ in range(draw(st.integers(1, 2))):
        paths = list(leaves(doc))
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "replace", "delete", "add", "scale"]))
        doc = mutate(doc, path, action, draw(hostile()))
    return doc


def exercise(sc):
    """Every model-level function on a valid spacecraft."""
    for axis in ("x", "y", "z", None):
        model = call(flexcraft.modal_model, sc, axis)
        if model is not None and axis is not None:
            call(flexcraft.classify, model)
            call(flexcraft.transfer_function, model)
            # reduce's error search costs ~0.4 ms × ω_max/ω_min (docs/robustness.md,
            # open defect): keep the run bounded.
            if model.n_modes and model.omega[-1] <= 1e3 * model.omega[0]:
                call(flexcraft.reduce, model)
    call(flexcraft.lagrange_model, sc)
    call(flexcraft.lagrange_model, sc, condensed=True)


@pytest.mark.filterwarnings("ignore::flexcraft.PlausibilityWarning")  # mutated values: implausible on purpose
@FUZZ
@given(mutated_docs())
def test_random_dicts_are_accepted_or_rejected_with_a_model_error(doc):
    sc = call(Spacecraft.from_dict, doc)
    if sc is not None:
        exercise(sc)
        assert Spacecraft.from_dict(sc.to_dict()) == sc


@FUZZ
@given(mutated_docs())
def test_random_toml_files_are_accepted_or_rejected_with_a_model_error(doc):
    try:
        text = tomli_w.dumps(doc)
    except Exception:  # not representable in TOML (None, numpy scalars, ...): not our concern
        return
    sc = call(flexcraft.loads, text)
    if sc is not None:
        exercise(sc)


@FUZZ
@given(st.text(max_size=200))
def test_random_text_is_not_a_crash(text):
    call(flexcraft.loads, text)
    call(flexcraft.loads, "[hub]\nmass = 1\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n" + text)


def test_missing_files_stay_file_not_found():
    with pytest.raises(FileNotFoundError):
        flexcraft.load("/nonexistent/craft.toml")
    with pytest.raises(FileNotFoundError):
        flexcraft.modal_model("/nonexistent/craft.toml")


# -- arguments of the public functions ----------------------------------------------------

SC = Spacecraft.from_dict(mixed())
SMALL = Spacecraft.from_dict({"hub": hub(), "hinged_panel": [hinged_panel()], "platform": [platform()]})
MODEL = flexcraft.modal_model(SC, "z")
#: Two modes: the closed-loop laws cost per mode and per event.
LIGHT = flexcraft.modal_model(Spacecraft.from_dict({"hub": hub(), "hinged_panel": [hinged_panel()]}), "y")

ARG = st.one_of(hostile(), st.sampled_from(["x", "y", "z", "free", "locked", "eigen", "partial_fraction",
                                             "excitability", "frequency", "acceleration", "torque"]))


@FUZZ
@given(axis=ARG, translation=ARG, cluster_tol=ARG, method=ARG)
def test_modal_model_arguments(axis, translation, cluster_tol, method):
    call(flexcraft.modal_model, SC, axis, translation=translation, cluster_tol=cluster_tol, method=method)
    call(flexcraft.lagrange_model, SC, translation=translation, condensed=cluster_tol)


@FUZZ
@given(reference_time=ARG, threshold=ARG, method=ARG, n_modes=ARG, keep=ARG, f=ARG, horizon=ARG)
def test_classify_and_reduce_arguments(reference_time, threshold, method, n_modes, keep, f, horizon):
    call(flexcraft.classify, MODEL, reference_time=reference_time)
    call(flexcraft.reduce, MODEL, threshold=threshold, method=method, n_modes=n_modes, keep=keep, f=f,
         horizon=horizon)
    call(MODEL.alpha_c, f)
    call(MODEL.step_response, [0.0, 1.0, 2.0], f)


PATHS = ["hub.mass", "hub.inertia[2][2]", "hinged_panel[0].stiffness", "platform[0].length",
         "hinged_panel[*].mass", "platform[0].inertia[0][1]", "hub.nope", "platform[3].mass", "x"]


def mostly(valid, invalid=None):
    """Three valid draws in four, else a hostile one."""
    invalid = hostile() if invalid is None else invalid
    return st.integers(0, 3).flatmap(lambda i: invalid if i == 0 else valid)


@FUZZ
@given(
    path=mostly(st.sampled_from(PATHS[:6]), st.sampled_from(PATHS[6:])),
    values=mostly(st.lists(st.floats(1e-2, 1e4), min_size=1, max_size=3),
                  st.lists(st.one_of(st.floats(1e-3, 1e4), hostile()), max_size=3)),
    axis=mostly(st.sampled_from(["x", "y", "z", None]), ARG),
    f=mostly(st.floats(1e-3, 10)),
    reference_time=mostly(st.floats(1e-2, 1e2)),
    mac_min=mostly(st.floats(0, 1)),
)
def test_portrait_arguments(path, values, axis, f, reference_time, mac_min):
    try:
        sweeps = {path: values}
    except TypeError:  # an unhashable path
        sweeps = [path]
    call(flexcraft.portrait, SMALL, sweeps, axis=axis, f=f, reference_time=reference_time, mac_min=mac_min,
         progress=False)


VALID_LAWS = st.one_of(
    st.builds(OpenLoop, st.floats(-1, 1)),
    st.builds(Relay, st.floats(0.01, 1), st.floats(1e-4, 1e-2), hysteresis=st.floats(0, 1e-4),
              lead=st.floats(0, 5), min_on=st.floats(0, 0.5)),
    st.builds(PD, st.floats(1e-6, 10), st.floats(0, 100), torque_limit=st.floats(1e-3, 10)),
)
LAWS = mostly(VALID_LAWS, st.one_of(
    st.builds(OpenLoop, hostile()),
    st.builds(Relay, hostile(), hostile()),
    st.builds(Relay, st.floats(0.01, 10), st.floats(1e-4, 0.1), hysteresis=hostile()),
    st.builds(PWPF, hostile(), hostile(), hostile()),
    # kp below ~1e-30 is an open defect (test_pd_with_a_negligible_kp below).
    st.builds(PD, hostile().filter(lambda v: not (isinstance(v, float) and 0 < v < 1e-30)), hostile(),
              torque_limit=hostile()),
    hostile(),
))


@FUZZ
@given(t_end=st.one_of(st.floats(-1, 200), hostile()), t_eval=st.one_of(st.just(None), hostile()))
def test_simulate_horizons(t_end, t_eval):
    call(flexcraft.simulate, MODEL, OpenLoop(0.01), t_end=t_end, t_eval=t_eval)


@FUZZ
@given(data=st.data())
def test_simulate_laws_and_states(data):
    # Constructing a law may already reject its arguments.
    law = call(data.draw, LAWS, nan_check=False)  # a law's constructor may reject its arguments
    if law is None:
        return
    x0 = data.draw(mostly(st.one_of(st.just(None), st.lists(st.floats(-1e-2, 1e-2), min_size=2, max_size=2))))
    damping = data.draw(mostly(st.floats(0, 0.5)))
    call(flexcraft.simulate, LIGHT, law, t_end=data.draw(st.floats(0.1, 50)), x0=x0, damping=damping,
         max_switches=2000)


def _closed_loop_reference(model, kp, kd, x0, t):
    """Sensor attitude of the unsaturated PD loop by the matrix exponential (an independent route)."""
    from scipy.linalg import expm

    from flexcraft.phase import plant

    pl = plant(model)
    size = 2 + 2 * pl.n
    a = np.zeros((size, size))
    a[0, 1] = 1.0
    for i, w in enumerate(pl.omega):
        a[2 + 2 * i, 3 + 2 * i], a[3 + 2 * i, 2 + 2 * i] = 1.0, -(w**2)
    b, c_att, c_rate = np.zeros(size), np.zeros(size), np.zeros(size)
    b[1], b[3::2] = pl.rigid[0, 0], pl.gain[:, 0]
    c_att[0], c_att[2::2] = 1.0, pl.gain[:, 0]
    c_rate[1], c_rate[3::2] = 1.0, pl.gain[:, 0]
    closed = a - np.outer(b, kp * c_att + kd * c_rate)
    z0 = pl.state_from_user(x0)
    return np.array([c_att @ expm(closed * tk) @ z0 for tk in t])


def test_pd_with_a_negligible_kp_is_a_pure_rate_damper():
    # The rigid closed-loop pole underflows to λ = 0: simulate takes its λ → 0
    # limits (no 0/0, no cancellation of amp/λ terms) and stays exact.
    x0, t = (0.01, 1e-3), np.linspace(0.0, 10.0, 11)
    sim = flexcraft.simulate(LIGHT, PD(1e-38, 1.0, torque_limit=1.0, momentum_limit=10.0), t_end=10.0,
                             x0=x0, t_eval=t)
    assert np.all(np.isfinite(sim.work))
    np.testing.assert_allclose(sim.alpha, _closed_loop_reference(LIGHT, 1e-38, 1.0, x0, t), rtol=0, atol=1e-14)
    # Energy bookkeeping of the damper (work = change of energy) holds through the limits.
    np.testing.assert_allclose(sim.work, sim.energy - sim.energy[0], rtol=0, atol=1e-12 * sim.energy[0])


def test_pd_with_a_tiny_kp_matches_the_matrix_exponential():
    # kp = 1e-30: the closed loop is graded (its θ̄ column is ~1e-33), eig's
    # eigenpairs are refined and the slow/fast rigid pair is propagated by expm.
    x0, t = (0.01, 1e-3), np.linspace(0.0, 10.0, 11)
    sim = flexcraft.simulate(LIGHT, PD(1e-30, 1.0, torque_limit=1.0), t_end=10.0, x0=x0, t_eval=t)
    np.testing.assert_allclose(sim.alpha, _closed_loop_reference(LIGHT, 1e-30, 1.0, x0, t), rtol=0, atol=1e-12)


@pytest.mark.parametrize(("kp", "kd", "name"), [(1e300, 1.0, "kp"), (1e20, 1.0, "kp"), (2.0, 1e300, "kd"),
                                               (2.0, 1e30, "kd"), (1e300, 1e300, "kp")])
def test_pd_gains_beyond_what_double_precision_resolves_name_the_gain(kp, kd, name):
    # Refused from the inputs (ε‖F‖ against the hub-fixed mode), not left to a
    # warning or an overflow that fires on some CPUs and BLAS kernels only.
    for x0 in (None, (0.01, 0.0)):
        with np.errstate(all="warn"), pytest.raises(flexcraft.ModelError, match=rf"^{name}: .* too stiff"):
            flexcraft.simulate(LIGHT, PD(kp, kd, torque_limit=1.0), t_end=2.0, x0=x0, progress=False)


def test_a_stiff_pd_loop_below_the_refusal_keeps_the_energy_balance():
    # kp = 1e14 N·m/rad (a 4e5 rad/s loop, ε‖F‖₁ = 2.6e-4 of the hub-fixed mode) is
    # accepted: the energy the loop removes is the work its torque did (independent
    # bookkeeping) to the 1e-3 of the hub-fixed mode the refusal guarantees
    # (measured 1.6e-6; 5e-14 at kp = 1e6).
    sim = flexcraft.simulate(LIGHT, PD(1e14, 1.0), t_end=2.0, x0=(0.0, 0.01), progress=False)
    np.testing.assert_allclose(sim.energy - sim.energy[0], sim.work, rtol=0, atol=1e-3 * sim.energy[0])
    assert sim.work[-1] < 0  # the loop did take energy out


@settings(max_examples=25, deadline=None)
@given(log_kp=st.floats(-30.0, 6.0), log_kd=st.floats(-8.0, 4.0), rate=st.floats(-1e-2, 1e-2))
def test_pd_over_many_orders_of_kp_and_kd_matches_the_matrix_exponential(log_kp, log_kd, rate):
    # Linear (unsaturated) PD from kp ~ 0 (a rate damper) to stiff loops, kd from a
    # nearly defective double integrator (both rigid poles ~ 0) to an overdamped one.
    kp, kd = 10.0**log_kp, 10.0**log_kd
    x0, t = (0.01, rate), np.linspace(0.0, 10.0, 6)
    sim = flexcraft.simulate(LIGHT, PD(kp, kd), t_end=10.0, x0=x0, t_eval=t, progress=False)
    ref = _closed_loop_reference(LIGHT, kp, kd, x0, t)
    scale = 0.01 + 10.0 * abs(rate)  # the attitude the initial state can reach over 10 s
    np.testing.assert_allclose(sim.alpha, ref, rtol=0, atol=1e-10 * scale)


@FUZZ
@given(
    num=st.one_of(hostile(), st.lists(st.one_of(st.floats(-1e3, 1e3), hostile()), max_size=7)),
    den=st.one_of(hostile(), st.lists(st.one_of(st.floats(-1e3, 1e3), hostile()), max_size=9)),
    inertia=ARG,
    k_min=ARG,
    input_=ARG,
)
def test_transfer_function_arguments(num, den, inertia, k_min, input_):
    call(flexcraft.transfer_function, MODEL, input=input_, k_min=k_min)
    call(flexcraft.modal_from_transfer_function, num, den, inertia=inertia)
    call(flexcraft.modal_from_transfer_function, num, den, input=input_, rtol=k_min)


@FUZZ
@given(
    omega=st.lists(st.floats(1e-2, 1e2), min_size=1, max_size=6, unique=True),
    k=st.lists(st.floats(1e-3, 10), min_size=6, max_size=6),
)
def test_a_recovered_model_is_right_or_the_call_says_it_cannot_be(omega, k):
    # Through C(s), D(s) and back: either ConditioningError, or the modes.
    w = np.sort(np.array(omega))
    kk = np.array(k[: w.size])
    model = dataclasses.replace(MODEL, omega=w, k=kk, participation=np.sqrt(kk / MODEL.inertia), clusters=())
    tf = call(flexcraft.transfer_function, model)
    assert tf is not None
    back = call(flexcraft.modal_from_transfer_function, tf.num, tf.den)
    if back is not None:
        # Frequencies closer than the clustering tolerance merge, with their k summed
        # (a cluster keeps its members, the first carrying the sum: compare the sums).
        if back.n_modes == w.size and np.all(np.diff(w) > 1e-6 * w[1:]):
            np.testing.assert_allclose(back.omega, w, rtol=1e-6)
            np.testing.assert_allclose(back.k, kk, rtol=1e-6, atol=1e-6 * (1 + kk.sum()))
        assert back.k.sum() == pytest.approx(kk.sum(), rel=1e-6)


# -- the native module itself ----------------------------------------------------------------

KINDS = ["hub", "solar_panel", "platform", "hinged_panel", "beam", "modal_appendage", "rotor"]


@FUZZ
@given(
    kinds=st.lists(st.sampled_from(KINDS), max_size=4),
    offsets=st.lists(st.integers(-3, 90), max_size=6),
    params=st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=90),
    fit=st.booleans(),
    translation=st.sampled_from(["free", "locked", "pinned"]),
)
def test_the_native_module_takes_any_flat_description(kinds, offsets, params, fit, translation):
    # flexcraft._core is private, but reachable: it must raise, never panic.
    from flexcraft import _core

    if fit and offsets:
        params = (params + [1.0] * 90)[: max(offsets[-1], 0)]
    offs, par = np.array(offsets, dtype=np.int64), np.array(params, dtype=float)
    craft = call(_core.Craft, translation, kinds, offs, par, nan_check=False)
    if craft is not None:
        call(_core.lagrange_model, craft, False)
        call(_core.modal, craft, 1e-9)
        call(_core.structured_modal, craft, 1e-9)


# -- the command line ------------------------------------------------------------------------

BAD_FILES = sorted((pathlib.Path(__file__).parent / "bad_files").glob("*.toml"))


@pytest.mark.parametrize("path", BAD_FILES, ids=[p.stem for p in BAD_FILES])
def test_the_cli_rejects_every_bad_file_with_one_line_and_status_2(path, capsys):
    from flexcraft import cli

    fragment = path.read_bytes().split(b"\n", 1)[0].decode("ascii").split(": ", 2)[2]
    assert cli.main(["modes", str(path), "--axis", "z"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and fragment.splitlines()[0] in err
