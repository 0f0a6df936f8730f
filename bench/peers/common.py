"""Data, split, standardisation and metrics shared by the peer scripts.

Mirrors softik (DATA.md, CLI.md): repetitions with the same commanded
pressures are averaged into one pair (order of first appearance); the paper
split trains on the 1st, 3rd, 5th, ... distinct p1 level and tests on the
others; inputs (tip mm) and outputs (pressures kPa) are z-scored with the
training rows' mean and population standard deviation.

Loss, the same for every method: MSE = mean over training rows and the three
outputs of (prediction - target)^2 on the standardised outputs (softik's
reported train_loss; sklearn's loss_ is MSE / 2).
"""

import json
import sys

import numpy as np

P_MIN_KPA, P_MAX_KPA = 0.0, 200.0  # the limits softik's models clip to


def read_samples(path):
    """Returns (pressures_kpa, tips_mm) as float arrays, one row per record."""
    with open(path, encoding="utf-8-sig") as f:
        lines = [ln.strip() for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    header = [h.strip() for h in lines[0].split(",")]
    col = {name: i for i, name in enumerate(header)}
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    p = rows[:, [col["p1_kpa"], col["p2_kpa"], col["p3_kpa"]]]
    t = rows[:, [col["x_mm"], col["y_mm"], col["z_mm"]]]
    return p, t


def average_repetitions(p, t):
    """One pair per distinct commanded pressure vector, in order of first appearance."""
    index, order = {}, []
    for i, key in enumerate(map(tuple, p)):
        if key not in index:
            index[key] = []
            order.append(key)
        index[key].append(i)
    pressures = np.array(order)
    tips = np.array([t[index[k]].mean(axis=0) for k in order])
    return pressures, tips


def paper_split(pressures):
    """(train, test) row indices: alternate distinct p1 levels, the first trains."""
    levels = sorted(set(pressures[:, 0]))
    train_levels = set(levels[0::2])
    train = [i for i, p1 in enumerate(pressures[:, 0]) if p1 in train_levels]
    test = [i for i, p1 in enumerate(pressures[:, 0]) if p1 not in train_levels]
    return np.array(train), np.array(test)


class Problem:
    """The inverse problem tip -> pressures on the paper split, standardised."""

    def __init__(self, samples_path):
        pressures, tips = average_repetitions(*read_samples(samples_path))
        train, test = paper_split(pressures)
        self.x_mean, self.x_std = tips[train].mean(0), _std(tips[train])
        self.y_mean, self.y_std = pressures[train].mean(0), _std(pressures[train])
        self.x_train = (tips[train] - self.x_mean) / self.x_std
        self.y_train = (pressures[train] - self.y_mean) / self.y_std
        self.x_test = (tips[test] - self.x_mean) / self.x_std
        self.y_test_kpa = pressures[test]

    def train_mse(self, predict):
        """The common loss of a standardised predictor on the training rows."""
        return float(np.mean((predict(self.x_train) - self.y_train) ** 2))

    def test_metrics(self, predict):
        """CLI.md metrics on the test rows, predictions clipped to the limits."""
        f = np.clip(predict(self.x_test) * self.y_std + self.y_mean, P_MIN_KPA, P_MAX_KPA)
        t = self.y_test_kpa
        ss_res = ((f - t) ** 2).sum(0)
        ss_tot = ((t - t.mean(0)) ** 2).sum(0)
        r2 = float(np.mean(1.0 - ss_res / ss_tot))
        nz = t != 0
        mape = float(np.mean(np.abs(f[nz] - t[nz]) / np.abs(t[nz])) * 100.0)
        return {"test_r2": r2, "test_mape_pct": mape, "n_zero_excluded": int((~nz).sum())}


def _std(a):
    s = a.std(0)
    s[~(s > 0)] = 1.0  # a constant column gets 1, as in softik
    return s


def time_to_loss(trajectory, goal_mse, rtol=1e-9):
    """First time (s since fit start) at which the recorded MSE <= goal, or None.
    rtol absorbs the last-digit rounding between a trajectory's loss and the
    same loss recomputed after the fit."""
    for t_s, mse in trajectory:
        if mse <= goal_mse * (1.0 + rtol):
            return t_s
    return None


def emit(result):
    json.dump(result, sys.stdout)
    sys.stdout.write("\n")


def thin(trajectory):
    """Keeps the points where the MSE reaches a new minimum (enough for time_to_loss)."""
    kept, best = [], float("inf")
    for t_s, mse in trajectory:
        if mse < best:
            kept.append((t_s, mse))
            best = mse
    return kept
