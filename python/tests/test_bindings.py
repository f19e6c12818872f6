"""Tests of the Python bindings: every function, bad input, interruption, and agreement with
the command line to the last bit."""

import _thread
import csv
import json
import math
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import ridechaos as rc

REPO = Path(__file__).resolve().parents[2]


def cli_binary():
    """The `ridechaos` command built by `cargo test --release` / `cargo build --release`."""
    path = Path(os.environ.get("RIDECHAOS_BIN", REPO / "target" / "release" / "ridechaos"))
    if not path.is_file():
        pytest.skip(f"no ridechaos binary at {path} (build it with cargo build --release)")
    return path


def cli_json(*args):
    out = subprocess.run(
        [str(cli_binary()), *args, "--json"], check=True, capture_output=True, text=True
    )
    return json.loads(out.stdout)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# ----------------------------------------------------------------------- params, systems


def test_params_lists_every_parameter_with_unit_default_and_doc():
    table = {p["name"]: p for p in rc.params()}
    # Table 1 of the paper: sprung mass 1500 kg, forcing 3.2 Hz, front-right phase 35 deg.
    assert table["m_s"]["default"] == 1500.0 and table["m_s"]["unit"] == "kg"
    assert table["freq"]["default"] == 3.2 and table["freq"]["unit"] == "Hz"
    assert table["phase_fr"]["default"] == 35.0
    assert all(p["doc"] for p in table.values())


def test_systems_names_the_vehicle_and_the_validation_problems():
    assert rc.systems()[0] == "vehicle"
    assert {"lorenz", "rossler", "duffing", "torus", "forced-linear"} <= set(rc.systems())


def same_bits(a, b):
    """Whether `a` and `b` (dicts, lists, arrays, numbers) hold the same values to the bit."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(
            same_bits(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same_bits(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, float):
        return isinstance(b, float) and np.float64(a).tobytes() == np.float64(b).tobytes()
    return a == b


def test_every_instruction_choice_gives_the_same_bits():
    default = rc.instructions()
    assert default in {"avx512", "avx2", "baseline"}
    expected = rc.simulate(transient=5, periods=5)
    sweep = dict(param="phase_fr", values=np.linspace(0, 360, 13), mode="independent",
                 transient=5, periods=5)
    expected_sweep = rc.bifurcation(**sweep)
    try:
        for choice in ["baseline", "avx2", "avx512", "auto"]:
            try:
                used = rc.instructions(choice)
            except ValueError as e:
                assert "this processor has no" in str(e)
                continue
            if choice != "auto":
                assert used == choice
            assert same_bits(rc.simulate(transient=5, periods=5), expected), choice
            assert same_bits(rc.bifurcation(**sweep), expected_sweep), choice
    finally:
        rc.instructions("auto")
    assert rc.instructions() == default
    with pytest.raises(ValueError, match="auto, avx512, avx2, baseline"):
        rc.instructions("sse9")


# ----------------------------------------------------------------------- simulate


def test_simulate_returns_time_and_every_state_by_name():
    s = rc.simulate(transient=2, periods=3, samples_per_period=10, accelerations=True)
    assert len(s["t"]) == 31
    period = 1 / 3.2
    assert s["t"][0] == pytest.approx(2 * period) and s["t"][-1] == pytest.approx(5 * period)
    for name in ["z_s", "theta", "phi", "z_s_dot", "zu_fl", "z_a", "z_s_ddot"]:
        assert isinstance(s[name], np.ndarray) and s[name].shape == (31,)
    # 11 DOF: 22 states, 11 accelerations, and t.
    assert len(s) == 1 + 22 + 11


def test_simulate_seats_sets_the_degrees_of_freedom():
    s = rc.simulate(seats="none", transient=0, periods=1)
    assert len(s) == 1 + 14 and "z_a" not in s


def test_simulate_equals_the_command_line_to_the_last_bit(tmp_path):
    args = ["--transient", "7", "--periods", "5", "--set", "phase_fr=66", "--set", "k_b=25000"]
    cli = cli_json("simulate", *args, "--out", str(tmp_path / "sim"), "--no-figure")
    s = rc.simulate(transient=7, periods=5, phase_fr=66, k_b=25000)
    for name, value in cli["final_state"].items():
        assert s[name][-1] == value, name
    table = np.load(tmp_path / "sim" / "timeseries.npy")
    assert np.array_equal(table[:, 0], s["t"]) and np.array_equal(table[:, 1], s["z_a"])


def test_forced_linear_section_is_the_analytic_steady_state():
    # x'' + 2 zeta wn x' + wn^2 x = F cos(w t): steady state X cos(w t - delta).
    zeta, wn, force, w = 0.1, 1.0, 1.0, 0.8
    amplitude = force / math.hypot(wn**2 - w**2, 2 * zeta * wn * w)
    delta = math.atan2(2 * zeta * wn * w, wn**2 - w**2)
    section = rc.poincare(system="forced-linear", transient=100, periods=20)
    assert len(section["t"]) == 21
    assert np.allclose(section["x"], amplitude * math.cos(-delta), atol=1e-6)
    assert np.allclose(section["v"], -amplitude * w * math.sin(-delta), atol=1e-6)


# ----------------------------------------------------------------------- analyses


def test_classify_equals_the_command_line_json():
    cli = cli_json("classify", "--periods", "300", "--transient", "100", "--set", "phase_fr=66")
    cli.pop("elapsed_s")
    assert rc.classify(periods=300, transient=100, phase_fr=66) == cli
    # The vehicle's contact statistics per wheel; the paper's bilateral tyres never leave the
    # road but are in tension (pulled down by the road) part of the time.
    assert cli["tyre_contact"] == "bilateral"
    assert [c["corner"] for c in cli["contact"]] == ["fl", "fr", "rl", "rr"]
    assert all(c["flights"] == 0 and c["airborne_fraction"] == 0 for c in cli["contact"])
    assert all(0 < c["tension_fraction"] < 1 for c in cli["contact"])


def test_classify_validation_systems_give_their_known_verdicts():
    assert rc.classify(system="forced-linear")["verdict"] == "periodic"
    assert rc.classify(system="forced-linear")["period"] == 1
    assert "contact" not in rc.classify(system="forced-linear")
    # A linear oscillator forced at two incommensurate frequencies: its motion fills a torus,
    # but its exponent in the state space is -zeta*omega_n (the second forcing phase is not a
    # state) and no periodic orbit exists, so the grounded classifier will not guess.
    torus = rc.classify(system="torus")
    assert torus["verdict"] == "undetermined"
    assert "no stable periodic orbit confirmed" in torus["reason"]


def test_lyapunov_of_lorenz_is_the_published_value():
    # Lorenz (10, 28, 8/3): maximal exponent 0.9056 (Sprott, Chaos and Time-Series Analysis).
    r = rc.lyapunov(system="lorenz")
    assert r["mle_per_s"] == pytest.approx(0.9056, rel=0.03)
    assert r["t"].shape == r["running"].shape and r["running"][-1] == r["mle_per_s"]


def test_lyapunov_equals_the_command_line(tmp_path):
    args = ["--transient", "50", "--periods", "100"]
    cli = cli_json("lyapunov", *args, "--no-figure", "--out", str(tmp_path / "lyap"))
    r = rc.lyapunov(transient=50, periods=100)
    assert r["mle_per_s"] == cli["mle_per_s"]
    assert r["block_mean_per_s"] == cli["block_mean_per_s"]
    assert r["converged"] == cli["converged"]


def test_spectrum_peaks_at_the_forcing_frequency():
    s = rc.spectrum(system="forced-linear", periods=200)
    peak = s["freq_hz"][np.argmax(s["psd"])]
    assert peak == pytest.approx(0.8 / (2 * math.pi), abs=s["freq_hz"][1])
    # dB relative to 1 unit^2/Hz, floored at -300 dB.
    assert np.allclose(s["power_db"], np.maximum(10 * np.log10(s["psd"]), -300), atol=1e-9)


def test_welch_spectrum_has_the_segment_resolution():
    s = rc.spectrum(system="forced-linear", periods=200, segment=64 * 32)
    period = 2 * math.pi / 0.8
    assert s["freq_hz"][1] == pytest.approx(1 / (32 * period))


# ----------------------------------------------------------------------- sweeps


def test_bifurcation_equals_the_command_line_csv(tmp_path):
    out = tmp_path / "bif"
    subprocess.run(
        [str(cli_binary()), "bifurcation", "--param", "phase_fr", "--from", "0", "--to", "40",
         "--step", "10", "--coord", "z_s,theta", "--periods", "60", "--transient", "50",
         "--out", str(out)],
        check=True,
        capture_output=True,
    )
    b = rc.bifurcation(param="phase_fr", values=np.linspace(0, 40, 5), coord=["z_s", "theta"],
                       periods=60, transient=50)
    points = read_csv(out / "points.csv")
    assert [float(p["param"]) for p in points] == list(b["param"])
    assert [p["verdict"] for p in points] == b["verdict"]
    assert [int(p["period"]) if p["period"] else None for p in points] == b["period"]
    assert [int(p["distinct_points"]) if p["distinct_points"] else None for p in points] == \
        b["distinct_points"]
    samples = read_csv(out / "bifurcation.csv")
    for coord in ["z_s", "theta"]:
        rows = [r for r in samples if r["coord"] == coord]
        assert [float(r["value"]) for r in rows] == list(b["samples"][coord]["value"])
        assert [float(r["param"]) for r in rows] == list(b["samples"][coord]["param"])


def test_bifurcation_independent_down_visits_every_value():
    b = rc.bifurcation(param="phase_fr", values=[0, 10, 20], mode="independent",
                       direction="down", periods=20, transient=20, threads=2)
    assert list(b["param"]) == [20.0, 10.0, 0.0]
    assert len(b["verdict"]) == 3


def test_bifurcation_takes_any_evenly_spaced_array():
    # numpy.arange with a float step, numpy.linspace and a plain list give the same grid.
    kwargs = dict(param="phase_fr", mode="independent", periods=20, transient=20)
    by_arange = rc.bifurcation(values=np.arange(0.0, 25.0, 12.5), **kwargs)
    by_linspace = rc.bifurcation(values=np.linspace(0.0, 12.5, 2), **kwargs)
    by_list = rc.bifurcation(values=[0.0, 12.5], **kwargs)
    assert list(by_arange["param"]) == [0.0, 12.5]
    assert list(by_linspace["param"]) == [0.0, 12.5]
    assert by_list["verdict"] == by_arange["verdict"]
    single = rc.bifurcation(values=[66.0], **kwargs)
    assert list(single["param"]) == [66.0]


# ----------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: rc.simulate(m_s=-1), ["m_s"]),
        (lambda: rc.simulate(no_such_parameter=1), ["no_such_parameter"]),
        (lambda: rc.simulate(m_s=float("nan")), ["m_s"]),
        (lambda: rc.simulate(seats="x"), ["seats"]),
        (lambda: rc.simulate(steps_per_period=0), ["steps_per_period"]),
        (lambda: rc.simulate(integrator="euler"), ["integrator"]),
        (lambda: rc.classify(system="pendulum"), ["system"]),
        (lambda: rc.classify(coord="nope"), ["coord", "nope"]),
        (lambda: rc.bifurcation(param="nope", values=[0, 1]), ["param", "nope"]),
        (lambda: rc.bifurcation(param="phase_fr", values=[]), ["values", "at least one"]),
        (lambda: rc.bifurcation(param="phase_fr", values=[0, 10, 5]), ["values", "ascending"]),
        (lambda: rc.bifurcation(param="phase_fr", values=np.array([0.0, 1.0, 3.0])),
         ["values", "evenly spaced"]),
        (lambda: rc.bifurcation(param="phase_fr", values=[0, math.nan]), ["values", "finite"]),
        (lambda: rc.bifurcation(param="m_s", values=[-100, 0, 100]), ["m_s"]),
        (lambda: rc.bifurcation(param="phase_fr", values=[0, 1], mode="x"), ["mode"]),
    ],
)
def test_bad_input_raises_value_error_naming_the_parameter(call, words):
    with pytest.raises(ValueError) as err:
        call()
    for word in words:
        assert word in str(err.value)
    assert "--" not in str(err.value)


# ----------------------------------------------------------------------- threads, signals


def test_the_gil_is_released_during_a_call():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    started = time.time()
    rc.simulate(transient=0, periods=2000)
    elapsed = time.time() - started
    stop.set()
    worker.join()
    # The counting thread ran during the call (it would be stuck without the GIL).
    assert elapsed > 0.05 and len(ticks) > 10


def test_ctrl_c_interrupts_a_long_sweep():
    # Python's own Ctrl-C handler, also where this process was started with SIGINT ignored
    # (a background job of a shell without job control): `interrupt_main` does nothing then.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    started = time.time()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            rc.bifurcation(param="phase_fr", values=np.arange(0, 360, 0.1), mode="independent",
                           periods=200, transient=300)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # 3,600 points take about 14 s on two cores; the interruption ends the call within a few
    # lane groups.
    assert time.time() - started < 5
