"""PyTorch on softik's problem: one warm-up fit, then one timed fit; prints one
JSON object (seconds inside the process around the training loop).

  python3 torch_peer.py --data samples.csv --method lbfgs|sgd [--seed N]

3-13-3 nn.Sequential(Linear, Sigmoid, Linear) in float64, one thread, loss
MSE / 2 on the standardised outputs (softik's minimised E, so SGD's learning
rate means what softik's gd --lr means). lbfgs: torch.optim.LBFGS, strong
Wolfe line search, max_iter 2000 in one step(), default tolerances; sgd:
learning rate 0.01, 500 full-batch epochs.
"""

import argparse
import time

import torch

import common


def fit(problem, method, seed):
    torch.manual_seed(seed)
    net = torch.nn.Sequential(torch.nn.Linear(3, 13), torch.nn.Sigmoid(),
                              torch.nn.Linear(13, 3)).double()
    x = torch.from_numpy(problem.x_train)
    y = torch.from_numpy(problem.y_train)
    trace = []
    iterations = 0
    start = time.perf_counter()
    if method == "lbfgs":
        opt = torch.optim.LBFGS(net.parameters(), lr=1.0, max_iter=2000,
                                line_search_fn="strong_wolfe")

        def closure():
            opt.zero_grad()
            mse = torch.mean((net(x) - y) ** 2)
            (0.5 * mse).backward()
            trace.append((time.perf_counter(), mse.item()))
            return 0.5 * mse

        opt.step(closure)
        iterations = opt.state[opt._params[0]]["n_iter"]
    else:
        opt = torch.optim.SGD(net.parameters(), lr=0.01)
        for iterations in range(1, 501):
            opt.zero_grad()
            mse = torch.mean((net(x) - y) ** 2)
            (0.5 * mse).backward()
            opt.step()
            trace.append((time.perf_counter(), mse.item()))  # MSE before this step
    seconds = time.perf_counter() - start

    def predict(a):
        with torch.no_grad():
            return net(torch.from_numpy(a)).numpy()

    return predict, seconds, iterations, [(t - start, m) for t, m in trace]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--method", choices=["lbfgs", "sgd"], required=True)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(1)
    problem = common.Problem(args.data)
    fit(problem, args.method, args.seed)  # warm-up: first-call costs out of the timing
    predict, seconds, iterations, trace = fit(problem, args.method, args.seed)
    result = {"method": "torch-" + args.method, "library": "torch " + torch.__version__,
              "seconds": seconds, "iterations": int(iterations),
              "train_mse": problem.train_mse(predict), "trajectory": common.thin(trace)}
    result.update(problem.test_metrics(predict))
    common.emit(result)


if __name__ == "__main__":
    main()
