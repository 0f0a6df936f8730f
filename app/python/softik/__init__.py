"""softik from Python: inverse kinematics of three-chamber soft actuators.

The library the ``softik`` command line is made of, with numpy arrays:
float64, (N, 3), kPa and mm (DATA.md). Names follow the CLI (CLI.md)::

    import softik
    samples = softik.SimRig(seed=1).collect_grid()       # the paper's 6x6x6 grid
    model = softik.train(samples, model="bp", seed=1)    # softik train --model bp
    pressures, status = model.predict([[0.0, -20.0, 200.0]])
    run = softik.drive(model, softik.figure8())          # softik drive

Bad input raises :class:`InputError` (a ``ValueError``) with the CLI's
message (``file:line:col: ...``); other failures raise ``RuntimeError``.
Training, collection, driving and the study run with the GIL released;
Ctrl-C stops a training.
"""

import json
import os
import tempfile

import numpy as np

from . import _softik
from ._softik import ForwardModel, InputError, Model

__version__ = _softik.__version__
__all__ = [
    "InputError", "Model", "ForwardModel", "Samples", "Targets", "Run", "Calibration",
    "Rig", "SimRig", "read_samples", "read_elongation", "write_samples", "read_targets",
    "write_targets", "read_run", "load_model", "train", "calibrate", "figure8", "drive",
    "sweep", "study_paper", "STATUS",
]

#: The per-row status names of predictions and runs (DATA.md).
STATUS = ("ok", "clamped", "unreachable")


def _rows(values, name):
    """`values` as a float64 (N, 3) array, copied only when needed."""
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"{name}: expected an (N, 3) array of float, got shape {a.shape}")
    return a


def _seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise InputError(f"--seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def _column(values, n, name, dtype=np.float64):
    if values is None:
        return None
    a = np.ascontiguousarray(values, dtype=dtype)
    if a.shape != (n,):
        raise InputError(f"{name}: expected an (N,) array with one value per row (N = {n})")
    return a


class Samples:
    """A samples file (DATA.md): commanded ``pressures`` (N, 3) kPa -> measured
    ``tips`` (N, 3) mm, the optional columns ``rep`` (N,), ``measured`` (N, 3)
    kPa and ``t`` (N,) s (None when absent), and the provenance ``comments``."""

    def __init__(self, pressures, tips, rep=None, measured=None, t=None, comments=(), path=None):
        self.pressures = _rows(pressures, "pressures")
        self.tips = _rows(tips, "tips")
        n = len(self.pressures)
        if len(self.tips) != n:
            raise InputError(f"samples: {n} pressure rows but {len(self.tips)} tip rows")
        self.rep = _column(rep, n, "rep", np.int64)
        self.measured = None if measured is None else _rows(measured, "measured")
        self.t = _column(t, n, "t")
        self.comments = list(comments)
        self.path = None if path is None else os.fspath(path)

    @classmethod
    def _from(cls, d, path=None):
        return cls(d["pressures"], d["tips"], d["rep"], d["measured"], d["t"], d["comments"], path)

    def __len__(self):
        return len(self.pressures)

    def __repr__(self):
        where = f" from {self.path}" if self.path else ""
        return f"<softik.Samples {len(self)} rows{where}>"

    def write(self, path):
        """Writes the samples file (atomically, as the CLI writes it)."""
        _softik.write_samples(path, self.pressures, self.tips, self.rep, self.measured, self.t,
                              self.comments)


class Targets:
    """A targets file (DATA.md): desired ``tips`` (N, 3) mm, optional times
    ``t`` (N,) s, and the provenance ``comments``. Usable as an array (the tips)."""

    def __init__(self, tips, t=None, comments=(), path=None):
        self.tips = _rows(tips, "tips")
        self.t = _column(t, len(self.tips), "t")
        self.comments = list(comments)
        self.path = None if path is None else os.fspath(path)

    @classmethod
    def _from(cls, d, path=None):
        return cls(d["tips"], d["t"], d["comments"], path)

    def __array__(self, dtype=None):
        return self.tips if dtype is None else self.tips.astype(dtype)

    def __len__(self):
        return len(self.tips)

    def __repr__(self):
        return f"<softik.Targets {len(self)} waypoints>"

    def write(self, path):
        """Writes the targets file (atomically, as the CLI writes it)."""
        _softik.write_targets(path, self.tips, self.t, self.comments)


class Run:
    """A drive run (DATA.md): ``targets`` (N, 3) mm, ``commanded`` (N, 3) kPa,
    ``measured`` (N, 3) mm, ``error_mm`` (N,), ``status`` (N,) and ``comments``;
    on the simulated rig also the noise-free tip ``true_tips`` (N, 3) mm and
    its distance from the target ``true_error_mm`` (N,), else None."""

    def __init__(self, d):
        self.targets = d["targets"]
        self.commanded = d["commanded"]
        self.measured = d["measured"]
        self.error_mm = d["error_mm"]
        self.true_tips = d.get("true_tips")
        self.true_error_mm = d.get("true_error_mm")
        self.status = d["status"]
        self.comments = list(d["comments"])
        self.length_at_rest_mm = d.get("length_at_rest_mm")

    def __len__(self):
        return len(self.targets)

    def __repr__(self):
        return f"<softik.Run {len(self)} waypoints, mean error {self.error_mm.mean():.3f} mm>"

    def metrics(self):
        """Table 1's position error (CLI.md): mean, max and standard deviation
        of error_mm, and the mean as % of the length at rest when known; the
        same of true_error_mm (true_mean_mm, ...) on the simulated rig."""
        e = self.error_mm
        # The sample standard deviation, as softik drive and Table 1 report it.
        ddof = 1 if len(e) > 1 else 0
        out = {"n": len(e), "mean_mm": float(e.mean()), "max_mm": float(e.max()),
               "std_mm": float(e.std(ddof=ddof))}
        if self.length_at_rest_mm:
            out["mean_pct_length"] = 100.0 * out["mean_mm"] / self.length_at_rest_mm
        if self.true_error_mm is not None:
            t = self.true_error_mm
            out.update({"true_mean_mm": float(t.mean()), "true_max_mm": float(t.max()),
                        "true_std_mm": float(t.std(ddof=ddof))})
        return out


class Calibration:
    """``softik calibrate``'s result: k (1/MPa), l0 (mm) and mu0 (MPa) with
    their standard errors, the RMS residual (kPa), n, and the analytical model."""

    def __init__(self, d):
        self.model = d.pop("model")
        self.__dict__.update(d)

    @property
    def k(self):
        return self.k_per_mpa

    @property
    def l0(self):
        return self.l0_mm

    @property
    def mu0(self):
        return self.mu0_mpa

    def __repr__(self):
        return (f"<softik.Calibration k={self.k_per_mpa:.5g}+-{self.k_stderr:.2g} /MPa "
                f"l0={self.l0_mm:.5g}+-{self.l0_stderr:.2g} mm mu0={self.mu0_mpa:.5g} MPa>")


# ---- files -------------------------------------------------------------------

def read_samples(path):
    """Reads a samples file (DATA.md); InputError names file:line:col on bad content."""
    return Samples._from(_softik.read_samples(path), path)


def read_elongation(path):
    """Reads an elongation run (samples with p1 = p2 = p3 on every row)."""
    return Samples._from(_softik.read_elongation(path), path)


def write_samples(path, samples, tips=None, *, rep=None, measured=None, t=None, comments=()):
    """Writes a samples file: ``write_samples(path, samples)`` with a Samples,
    or ``write_samples(path, pressures, tips, rep=..., measured=..., t=..., comments=...)``."""
    if not isinstance(samples, Samples):
        samples = Samples(samples, tips, rep, measured, t, comments)
    samples.write(path)


def read_targets(path):
    """Reads a targets file (DATA.md) with its comments."""
    return Targets._from(_softik.read_targets(path), path)


def write_targets(path, targets, *, t=None, comments=()):
    """Writes a targets file from a Targets or an (N, 3) array of tips."""
    if not isinstance(targets, Targets):
        targets = Targets(targets, t, comments)
    targets.write(path)


def read_run(path):
    """Reads a drive run file (DATA.md)."""
    return Run(_softik.read_run(path))


def load_model(path):
    """Reads any model file (CLI.md: bp, analytical, inversion, ...)."""
    return _softik.load_model(path)


# ---- training and calibration ------------------------------------------------

def _data_file(data, tmp, name, writer):
    """(path to read, label for provenance): a path as given, or arrays
    written to a temporary file."""
    if isinstance(data, (str, os.PathLike)):
        return os.fspath(data), ""
    if not isinstance(data, Samples):
        pressures, tips = data
        data = Samples(pressures, tips)
    path = os.path.join(tmp, name)
    writer(path, data)
    source = f" from {data.path}" if data.path else ""
    return path, f"(array of {len(data)} rows{source})"


def train(samples, model="bp", seed=1, out=None, **options):
    """``softik train --data SAMPLES --model MODEL --seed SEED [--out OUT]``.

    ``samples``: a samples file's path, a :class:`Samples`, or a
    ``(pressures, tips)`` pair of (N, 3) arrays. ``options`` are the CLI's,
    with ``_`` for ``-`` and the same defaults: recipe="softik" (or "paper"),
    hidden=13, solver="lm", lr=0.01, epochs, goal, gd_mode="batch", restarts,
    input_decay, patience, validation (unset: the recipe's), split="paper",
    limits="0:200" (or a (min, max) pair), threads=0, members (ensemble), and
    for model="inversion" forward="bp", calibration=PATH, tolerance_mm. Returns the :class:`Model`
    (its ``training`` is the CLI's ``--json`` report); ``out`` also keeps the
    model file, byte for byte what ``softik train`` writes.
    """
    with tempfile.TemporaryDirectory(prefix="softik-") as tmp:
        data, label = _data_file(samples, tmp, "samples.csv", lambda p, s: s.write(p))
        target = os.fspath(out) if out is not None else os.path.join(tmp, "model.json")
        result = _softik.train(data, target, str(model), _seed(seed), options, label)
        if out is None:
            result._forget_path()
        return result


def calibrate(elongation, out=None, **options):
    """``softik calibrate --data ELONG [--out OUT]``: fits k and l0 of the
    analytical model to an elongation run (a path or a :class:`Samples`) and
    derives mu0, with standard errors. Options: limits, loss ("huber"),
    loss_scale, cap_mm (0), fixed_l0 (False), rig_config."""
    with tempfile.TemporaryDirectory(prefix="softik-") as tmp:
        data, label = _data_file(elongation, tmp, "elongation.csv", lambda p, s: s.write(p))
        return Calibration(_softik.calibrate(data, "" if out is None else os.fspath(out), options,
                                             label))


# ---- rigs ----------------------------------------------------------------------

def _limits_text(limits):
    if isinstance(limits, str):
        return limits
    lo, hi = limits
    return f"{float(lo)!r}:{float(hi)!r}"


class Rig:
    """A rig by the CLI's ``--rig`` spec: "sim" (the simulated rig),
    "serial:/dev/ttyACM0" (with cameras=), or "exec:COMMAND"."""

    def __init__(self, spec="sim", seed=1, config=None, limits="0:200", ideal=False, cameras=None):
        self._rig = _softik.Rig(str(spec), "" if config is None else os.fspath(config), _seed(seed),
                                bool(ideal), _limits_text(limits),
                                "" if cameras is None else os.fspath(cameras))

    limits = property(lambda self: self._rig.limits, doc="(min, max) kPa the rig enforces")
    length_at_rest_mm = property(lambda self: self._rig.length_at_rest_mm)
    description = property(lambda self: self._rig.description)
    elapsed_s = property(lambda self: self._rig.elapsed_s)

    def command(self, pressures):
        """Commands three chamber pressures (kPa) and waits until they settle;
        InputError, sending nothing, outside the rig's limits."""
        self._rig.command(pressures)

    def measure(self):
        """One tip measurement (3,) mm."""
        return self._rig.measure()

    def read_pressures(self):
        return self._rig.read_pressures()

    def vent(self):
        self._rig.vent()

    def collect_grid(self, levels=None, repeats=5, level_count=6):
        """``softik collect grid``: every combination of ``levels`` (kPa: a list or
        "MIN:MAX:STEP"; default ``level_count`` levels across the limits), ``repeats`` passes."""
        return Samples._from(self._rig.collect_grid(levels, level_count, repeats))

    def collect_elongation(self, step_kpa=20.0, repeats=5):
        """``softik collect elongation``: equal pressures in ``step_kpa`` steps."""
        return Samples._from(self._rig.collect_elongation(step_kpa, repeats))

    def __repr__(self):
        return f"<softik.Rig {self.description}>"


class SimRig(Rig):
    """The built-in simulated rig (``--rig sim``), seeded; ``config`` is a
    rig configuration file (``--rig-config``), ``ideal`` drops noise, ripple
    and hysteresis."""

    def __init__(self, seed=1, config=None, limits="0:200", ideal=False):
        super().__init__("sim", seed, config, limits, ideal)

    def equilibrium_tip(self, pressures):
        """The noise-free tip (3,) mm for pressures (3,) kPa, without history."""
        return self._rig.equilibrium_tip(pressures)

    def figure8(self, waypoints=41, **options):
        return figure8(waypoints, rig=self, **options)


def figure8(waypoints=41, rig=None, **options):
    """``softik trajectory figure8``: the figure-8 targets inside the simulated
    rig's workspace, checked reachable. Options: half_width_x, half_width_y,
    centre_x, centre_y, fill, mean_pressure, margin."""
    rig = SimRig() if rig is None else rig
    return Targets._from(rig._rig.figure8(waypoints, **options))


def drive(model, targets, rig=None, measurements=1, out=None):
    """``softik drive``: commands the rig (default ``SimRig(seed=1)``) along
    ``targets`` (a Targets or (N, 3) tips, solved as a path) and measures the
    tip; returns the :class:`Run` (and writes it to ``out`` when given)."""
    rig = SimRig() if rig is None else rig
    tips = np.asarray(targets.tips if isinstance(targets, Targets) else targets, dtype=np.float64)
    return Run(_softik.drive(model, tips, rig._rig, measurements, "" if out is None else os.fspath(out)))


def sweep(kind, samples, seed=1, threads=0, **options):
    """``softik sweep hidden|lr --data SAMPLES --json``: the paper's Fig. 5
    (kind="hidden": from_, to, repeats, trainers, lr) or Fig. 6 (kind="lr":
    lrs, hidden, repeats, trainers) study, with epochs, goal, gd_mode,
    input_decay, validation, split and limits as the CLI's. Returns the CLI's
    --json object: ``runs`` (one dict per training) and ``best``."""
    with tempfile.TemporaryDirectory(prefix="softik-") as tmp:
        data, _ = _data_file(samples, tmp, "samples.csv", lambda p, s: s.write(p))
        return json.loads(_softik.sweep(str(kind), data, _seed(seed), int(threads), options))


def study_paper(out, **options):
    """``softik study paper --out OUT``: the whole reproduction. Options as the
    CLI's with ``_`` for ``-`` (quick, seed, threads, repeats, from_, to,
    trainers, lrs, epochs, goal, waypoints, levels, grid_repeats, validation,
    cap_mm, fit_d, gd_mode, input_decay, rig, rig_config, limits, data,
    elongation, gnuplot, no_pointer). Returns Table 1 and the chosen model."""
    return _softik.study_paper(os.fspath(out), options)
