"""``flexcraft loop FILE --axis z``: margins of the attitude loop and how every
flexible mode is stabilised, for a PD/PID with roll-off and notches given as
options or in a controller TOML file::

    [controller]
    bandwidth = 0.02        # rad/s (or kp, kd, ki)
    damping = 0.7           # of the rigid closed loop, with bandwidth
    rolloff = [2, 0.2]      # order, rad/s
    notches = [[1.12, 0.05, 0.5]]   # frequency rad/s, depth, width
    sample_time = 0.1       # s (optional)
    delay = 0.02            # s (optional)
"""

from __future__ import annotations

import argparse
import tomllib
from typing import Any

from ..errors import ModelError
from .common import add_file, add_json, add_translation, load_spacecraft, print_json

#: Keys of a controller file.
KEYS = ("kp", "kd", "ki", "bandwidth", "damping", "rolloff", "notches", "sample_time", "delay")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("loop", help="margins of the attitude loop; gain- or phase-stabilised modes")
    add_file(p)
    p.add_argument("--axis", choices=("x", "y", "z"), default="z", help="control axis (default z)")
    p.add_argument("--controller", default=None, help="controller TOML file ([controller] table)")
    p.add_argument("--kp", type=float, default=None, help="proportional gain, N·m/rad")
    p.add_argument("--kd", type=float, default=None, help="derivative gain, N·m·s/rad")
    p.add_argument("--ki", type=float, default=None, help="integral gain, N·m/(rad·s)")
    p.add_argument("--bandwidth", type=float, default=None,
                   help="rigid closed-loop bandwidth ω_b, rad/s (kp = J ω_b², kd = 2ζ J ω_b)")
    p.add_argument("--cl-damping", type=float, default=None, help="rigid closed-loop ζ with --bandwidth (0.7)")
    p.add_argument("--rolloff", default=None, metavar="ORDER:FREQ", help="Butterworth roll-off, e.g. 2:0.2")
    p.add_argument("--notch", action="append", default=None, metavar="FREQ:DEPTH:WIDTH",
                   help="notch filter (repeatable), e.g. 1.12:0.05:0.5")
    p.add_argument("--sample-time", type=float, default=None, help="control period T, s (sampled loop, ZOH)")
    p.add_argument("--delay", type=float, default=None, help="computation delay, s (needs --sample-time)")
    p.add_argument("--damping", type=float, default=0.005, help="structural damping ζ of every mode (0.005)")
    p.add_argument("--sensor-lag", type=float, default=None, help="first-order sensor lag, s")
    p.add_argument("--actuator-lag", type=float, default=None, help="first-order actuator lag, s")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def _numbers(text: str, name: str, count: int) -> list[float]:
    parts = text.split(":")
    try:
        values = [float(x) for x in parts]
    except ValueError:
        values = []
    if len(values) != count:
        raise ModelError(name, f"expects {count} numbers separated by ':', got {text!r}")
    return values


def settings(args: argparse.Namespace) -> dict[str, Any]:
    """The controller settings: the file's, overridden by the options given."""
    out: dict[str, Any] = {}
    if args.controller is not None:
        with open(args.controller, "rb") as f:
            try:
                table = tomllib.load(f).get("controller")
            except tomllib.TOMLDecodeError as exc:
                raise ModelError(args.controller, f"TOML syntax: {exc}") from None
        if not isinstance(table, dict):
            raise ModelError(args.controller, "needs a [controller] table")
        for key in table:
            if key not in KEYS:
                raise ModelError(f"controller.{key}", f"unknown key; expected one of {', '.join(KEYS)}")
        out.update(table)
    given = {"kp": args.kp, "kd": args.kd, "ki": args.ki, "bandwidth": args.bandwidth, "damping": args.cl_damping,
             "sample_time": args.sample_time, "delay": args.delay}
    out.update({k: v for k, v in given.items() if v is not None})
    if args.rolloff is not None:
        order, freq = _numbers(args.rolloff, "--rolloff", 2)
        out["rolloff"] = [order, freq]
    if args.notch is not None:
        out["notches"] = [_numbers(n, "--notch", 3) for n in args.notch]
    return out


def controller(s: dict[str, Any], inertia: float) -> Any:
    """The LinearController the settings describe."""
    from ..control import LinearController

    rolloff = s.get("rolloff")
    if rolloff is not None:
        if not isinstance(rolloff, (list, tuple)) or len(rolloff) != 2 or float(rolloff[0]) != int(rolloff[0]):
            raise ModelError("rolloff", f"must be [order, frequency], got {rolloff!r}")
        rolloff = (int(rolloff[0]), float(rolloff[1]))
    options = {"rolloff": rolloff, "notches": tuple(tuple(n) for n in s.get("notches", ()))}
    if "bandwidth" in s:
        if "kp" in s or "kd" in s:
            raise ModelError("bandwidth", "give either a bandwidth or the gains kp, kd, not both")
        return LinearController.from_bandwidth(inertia, s["bandwidth"], s.get("damping", 0.7), ki=s.get("ki", 0.0),
                                               **options)
    if "kp" not in s:
        raise ModelError("kp", "give the gains (--kp, --kd) or --bandwidth, on the command line or in --controller")
    return LinearController(s["kp"], s.get("kd", 0.0), s.get("ki", 0.0), **options)


def run(args: argparse.Namespace) -> int:
    from ..loop import loop_analysis
    from ..modal import modal_model

    sc = load_spacecraft(args.file)
    model = modal_model(sc, args.axis, translation=args.translation)
    s = settings(args)
    a = loop_analysis(model, controller(s, model.inertia), damping=args.damping, sample_time=s.get("sample_time"),
                      delay=s.get("delay", 0.0), sensor_lag=args.sensor_lag, actuator_lag=args.actuator_lag)
    if args.json:
        print_json(a.to_dict())
    else:
        print(a)
    return 0
