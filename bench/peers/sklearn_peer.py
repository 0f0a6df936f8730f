"""scikit-learn's MLPRegressor on softik's problem: one warm-up fit, then one
timed fit; prints one JSON object (seconds inside the process around fit()).

  python3 sklearn_peer.py --data samples.csv --method lbfgs|adam [--seed N]

3-13-3, logistic hidden layer, identity output, no L2 penalty (alpha = 0).
lbfgs: max_iter 2000, other options at their defaults; adam: learning rate
0.01, 500 full-batch epochs (no early stop).
"""

import argparse
import time
import warnings

import sklearn
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor

import common


class TracedMlp(MLPRegressor):
    """Records (time, MSE) at every loss evaluation (lbfgs) or epoch (adam)."""

    def _loss_grad_lbfgs(self, *args):
        loss, grad = super()._loss_grad_lbfgs(*args)
        self.trace_.append((time.perf_counter(), 2.0 * loss))  # loss_ is MSE / 2
        return loss, grad

    def _update_no_improvement_count(self, *args):
        self.trace_.append((time.perf_counter(), 2.0 * self.loss_))
        super()._update_no_improvement_count(*args)


def make(method, seed, n_rows):
    common_args = dict(hidden_layer_sizes=(13,), activation="logistic", alpha=0.0,
                       random_state=seed)
    if method == "lbfgs":
        return TracedMlp(solver="lbfgs", max_iter=2000, **common_args)
    return TracedMlp(solver="adam", learning_rate_init=0.01, max_iter=500, batch_size=n_rows,
                     shuffle=False, n_iter_no_change=10**6, **common_args)


def fit(problem, method, seed):
    model = make(method, seed, len(problem.x_train))
    model.trace_ = []
    start = time.perf_counter()
    model.fit(problem.x_train, problem.y_train)
    seconds = time.perf_counter() - start
    return model, seconds, [(t - start, mse) for t, mse in model.trace_]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--method", choices=["lbfgs", "adam"], required=True)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    warnings.simplefilter("ignore", ConvergenceWarning)
    problem = common.Problem(args.data)
    fit(problem, args.method, args.seed)  # warm-up: first-call costs out of the timing
    model, seconds, trace = fit(problem, args.method, args.seed)
    result = {"method": "sklearn-" + args.method, "library": "scikit-learn " + sklearn.__version__,
              "seconds": seconds, "iterations": int(model.n_iter_),
              "train_mse": problem.train_mse(model.predict), "trajectory": common.thin(trace)}
    result.update(problem.test_metrics(model.predict))
    common.emit(result)


if __name__ == "__main__":
    main()
