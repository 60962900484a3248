"""``flexcraft simulate``: JSON, figure, errors."""

from __future__ import annotations

import json

import numpy as np

from flexcraft.cli import main


def test_open_loop_json_is_eq_22_23(capsys):
    assert main(["simulate", "eo_smallsat", "--axis", "x", "--law", "open-loop", "--torque", "0.01",
                 "--t-end", "10", "--samples", "11", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    from flexcraft import examples, modal_model

    m = modal_model(examples.load("eo_smallsat"), "x")
    t = np.array(out["t"])
    f = 0.01 / m.inertia
    want = m.rigid_gain * f * t**2 / 2 + (m.alpha_c(f) * (1 - np.cos(np.outer(t, m.omega)))).sum(axis=1)
    np.testing.assert_allclose(out["alpha"], want, rtol=1e-10, atol=1e-15)
    assert out["switch_times"] == [] and set(out) >= {"t", "alpha", "rate", "torque", "switch_times", "impulse"}


def test_relay_writes_a_figure(tmp_path, capsys):
    fig = tmp_path / "sim.png"
    assert main(["simulate", "eo_smallsat", "--axis", "x", "--law", "relay", "--torque", "0.05", "--deadband", "1e-3",
                 "--hysteresis", "2e-4", "--lead", "2", "--alpha0", "0.01", "--t-end", "100",
                 "--out", str(fig), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["firings"] > 0 and len(out["switch_times"]) >= out["firings"]
    assert fig.stat().st_size > 10_000


def test_bad_input_exits_2(capsys):
    assert main(["simulate", "eo_smallsat", "--axis", "x", "--law", "relay", "--deadband", "-1", "--t-end", "10"]) == 2
    err = capsys.readouterr().err
    assert "deadband" in err and len(err.strip().splitlines()) == 1


def test_a_horizon_beyond_the_float_range_is_one_line_without_a_warning(capsys):
    # linspace(0, inf) used to print a numpy RuntimeWarning before the error.
    assert main(["simulate", "eo_smallsat", "--axis", "x", "--law", "relay", "--t-end", "1e400"]) == 2
    err = capsys.readouterr().err
    assert "--t-end: must be a finite time > 0 s, got inf" in err and len(err.strip().splitlines()) == 1


def test_the_capture_is_in_the_json_and_the_text_and_agrees_with_python(capsys):
    import flexcraft
    from flexcraft.control import Relay

    args = ["simulate", "geo_comsat", "--axis", "z", "--law", "relay", "--torque", "10", "--deadband", "1e-3",
            "--hysteresis", "2e-4", "--alpha0", "0.01", "--t-end", "200"]
    assert main([*args, "--lead", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    sim = flexcraft.simulate(flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "z"),
                             Relay(10.0, 1e-3, hysteresis=2e-4, lead=2.0), t_end=200.0, x0=(0.01, 0.0))
    assert out["capture_time"] == sim.capture_time and out["outcome"] == "captured"
    assert out["capture_band"] == [1e-3] and len(out["pulses"]) == out["firings"]
    assert main([*args, "--lead", "2"]) == 0
    assert f"captured in ±0.001 rad at t = {sim.capture_time:.6g} s" in capsys.readouterr().out
    # Without the rate term: not captured, and warned (one line on stderr).
    assert main([*args, "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["capture_time"] is None and out["outcome"] == "diverging"
    assert captured.err.startswith("flexcraft simulate: warning: the closed loop diverges")
    assert main([*args, "--lead", "2", "--min-impulse-bit", "0.3"]) == 0
    err = capsys.readouterr().err
    assert "warning: " in err and "thruster pulses deliver less than the minimum impulse bit 0.3 N·m·s" in err
