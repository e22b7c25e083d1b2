"""The batched VIP policies agree with the sequential reference (the speed issue's contract)."""

import warnings

import numpy as np
import pytest

import plants
import vip
from vip import batch_projection as bp
from vip import i_projection as ip
from vip.base import HistoryLearner
from vip.batch_policy import vip_policies
from vip.gaussian import safe_cholesky
from vip.optimize import barzilai_borwein, gradient_descent, gradient_descent_batch
from vip.vip_learner import VIP, standardise, vip_policy


def random_batch(rng, B=4, N=200, d_s=2, d_w=5, J=3, learn_sigma=True):
    D = d_s + d_w
    X = np.hstack([rng.normal(size=(N, d_s)), rng.uniform(size=(N, d_w))])
    A = rng.normal(size=(B, J, D, D))
    Sigma_prev = np.einsum("zjab,zjcb->zjac", A, A) / D + 0.01 * np.eye(D)
    mu_0 = np.hstack([rng.normal(size=(B, d_s)), np.full((B, d_w), 0.5)])
    S_0 = np.r_[np.full(d_s, 1e-6), np.full(d_w, 1e6)]
    log_p = np.maximum(-rng.exponential(3.0, (B, N)), -10.0)
    sigma2 = None if learn_sigma else np.full((B, D), 0.05)
    pb = bp.BatchProblem(bp.Moments.of(X), log_p, mu_0, S_0, Sigma_prev, sigma2)
    n_sigma = D if learn_sigma else 0
    theta = np.hstack([rng.normal(size=(B, N)) * 0.5, np.full((B, 1), np.log(2.0)),
                       np.full((B, 1), np.log(0.05)), np.full((B, n_sigma), -2.0),
                       np.full((B, J), -2.0)])  # fmt: skip
    return pb, theta


@pytest.mark.parametrize("learn_sigma", [True, False])
def test_one_evaluation_matches_the_reference(learn_sigma):
    pb, theta = random_batch(np.random.default_rng(0), learn_sigma=learn_sigma)
    f = bp.forward(theta, pb)
    grad = bp.gradient(f, pb)
    for b in range(pb.B):
        value, g_ref = ip.kl_and_gradient(theta[b], pb.problem(b))
        assert f.kl[b] == pytest.approx(value, rel=1e-10)
        np.testing.assert_allclose(grad[b], g_ref, rtol=1e-8, atol=1e-10 * np.abs(g_ref).max())
        mu, Sigma = ip.model(theta[b], pb.problem(b))
        mu_b, Sigma_b = bp.model(f, pb)
        np.testing.assert_allclose(mu_b[b], mu, rtol=1e-10)
        np.testing.assert_allclose(Sigma_b[b], Sigma, rtol=1e-10)


def test_a_problem_without_a_covariance_does_not_disturb_the_others():
    pb, theta = random_batch(np.random.default_rng(1))
    Sigma_prev = pb.Sigma_prev.copy()
    Sigma_prev[2] = -10.0 * np.eye(pb.D)  # C_0 = k sigma^2 I - 10 sum c_j I: not PD
    broken_pb = bp.BatchProblem(pb.moments, pb.log_p, pb.mu_0, pb.S_0, Sigma_prev)
    broken = theta.copy()
    broken[2, pb.N] = 10.0  # alpha >> sum v: Sigma ~ C_0
    f_ok, f_bad = bp.forward(theta, pb), bp.forward(broken, broken_pb)
    assert np.isfinite(f_ok.kl).all()
    assert f_bad.kl[2] == np.inf and not f_bad.ok[2]
    keep = [0, 1, 3]
    np.testing.assert_allclose(f_bad.kl[keep], f_ok.kl[keep], rtol=1e-14)
    g_bad = bp.gradient(f_bad, broken_pb)
    assert np.all(g_bad[2] == 0.0)
    np.testing.assert_allclose(g_bad[keep], bp.gradient(f_ok, pb)[keep], rtol=1e-12)


class _Quadratic:
    """A batch of ill-conditioned quadratics, with a state as the batched optimiser wants."""

    def __init__(self, scale, centre):
        self.scale, self.centre = scale, centre

    def value(self, theta, b):
        return float(np.sum(self.scale[b] * (theta - self.centre[b]) ** 2))

    def grad(self, theta, b):
        return 2 * self.scale[b] * (theta - self.centre[b])

    class State:
        def __init__(self, theta, idx):
            self.theta, self.idx = theta, idx

        def take(self, mask):
            return _Quadratic.State(self.theta[mask], self.idx[mask])

        def put(self, idx, other):
            self.theta[idx], self.idx[idx] = other.theta, other.idx

    def evaluate(self, theta, idx):
        values = np.array([self.value(t, b) for t, b in zip(theta, idx, strict=True)])
        return values, self.State(theta, idx)

    def gradient(self, state, idx):
        return np.array([self.grad(t, b) for t, b in zip(state.theta, idx, strict=True)])

    def sequential(self, theta0, b, **kw):
        """``gradient_descent`` on problem ``b`` alone, the reference for a batch row."""

        def fun(th):
            return self.value(th, b), self.grad(th, b)

        return gradient_descent(fun, lambda th: self.value(th, b), theta0, **kw)

    def batched(self, theta0, **kw):
        """``gradient_descent_batch`` on all problems: their results and the final state."""

        def concat(states):
            return _Quadratic.State(
                np.concatenate([s.theta for s in states]), np.concatenate([s.idx for s in states])
            )

        return gradient_descent_batch(self.evaluate, self.gradient, theta0, concat=concat, **kw)


@pytest.mark.parametrize("line_search", ["double", "adaptive", "bb"])
def test_the_batched_optimiser_takes_each_problems_own_path(line_search):
    rng = np.random.default_rng(2)
    B, n = 5, 6
    problem = _Quadratic(10.0 ** rng.uniform(-2, 2, size=(B, n)), rng.normal(size=(B, n)))
    theta0 = rng.normal(size=(B, n))
    runs, final = problem.batched(theta0, n_iter=15, line_search=line_search)
    for b in range(B):
        ref = problem.sequential(theta0[b], b, n_iter=15, line_search=line_search)
        np.testing.assert_allclose(runs[b].theta, ref.theta, rtol=1e-12, atol=1e-14)
        assert runs[b].value == pytest.approx(ref.value, rel=1e-12)
        assert runs[b].n_iter == ref.n_iter
        assert ref.value < problem.value(theta0[b], b)
        np.testing.assert_array_equal(final.theta[b], runs[b].theta)  # the state at the end


@pytest.mark.parametrize("line_search", ["double", "bb"])
def test_a_subnormal_gradient_is_stationary_without_an_overflow(line_search):
    """Its first step ``first_step / |g|_inf`` overflows: before, 30 backtracks of inf * g
    were evaluated under a RuntimeWarning; now the problem stops as at a zero gradient."""
    rng = np.random.default_rng(3)
    B, n = 3, 4
    scale = 10.0 ** rng.uniform(-1, 1, size=(B, n))
    scale[1] = 1e-310  # its gradient 2 * scale * (theta - centre) is subnormal
    problem = _Quadratic(scale, rng.normal(size=(B, n)))
    theta0 = rng.normal(size=(B, n))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow warning fails the test
        runs, _ = problem.batched(theta0, n_iter=10, line_search=line_search)
        refs = [
            problem.sequential(theta0[b], b, n_iter=10, line_search=line_search) for b in range(B)
        ]
    for run in (runs[1], refs[1]):
        np.testing.assert_array_equal(run.theta, theta0[1])
        assert (run.n_iter, run.n_evals) == (0, 1)
    for b in (0, 2):
        np.testing.assert_allclose(runs[b].theta, refs[b].theta, rtol=1e-12, atol=1e-14)
        assert runs[b].n_iter == refs[b].n_iter > 0


def cannon_window(n=300, seed=0):
    plant = plants.make("cannon")
    rng = np.random.default_rng(seed)
    s = plant.sample_contexts(n, rng)
    w = rng.uniform(size=(n, plant.param_dim))
    C = np.asarray(plant.evaluate(s, w).cost, dtype=float)
    C[:3] = np.inf  # failed episodes take part too
    centre, scale = standardise(s)
    S0 = (plant.sample_contexts(5, rng) - centre) / scale
    return (s - centre) / scale, w, C, S0


@pytest.mark.parametrize(
    "options",
    [
        dict(projection="I", L=4),
        dict(projection="I", L=4, learn_sigma=False, init_action_var=0.05),
        dict(projection="I", L=4, learn_sigma=False, sigma2_action=0.05),
        dict(projection="I", L=4, learn_sigma=False, init_action_var=0.05, c0_growth_max=1.0),
        dict(projection="I", L=4, target_weights="v", warm_start="weights"),
        dict(projection="I", L=4, line_search="adaptive"),
        dict(projection="I", L=4, line_search="bb"),
        dict(projection="M", L=4),
        dict(projection="M", L=4, target_weights="model"),
    ],
    ids=[
        "I",
        "I-diag",
        "I-diag-flat-Sigma_0",
        "I-diag-C_0-bounded",
        "I-literal",
        "I-adaptive",
        "I-bb",
        "M",
        "M-model",
    ],
)
def test_batched_policies_agree_with_the_sequential_reference(options):
    s, w, C, S0 = cannon_window()
    batch = vip_policies(s, w, C, S0, **options)
    for s0, got in zip(S0, batch, strict=True):
        ref = vip_policy(s, w, C, s0, **options)
        scale = np.max(np.abs(ref.cov))
        np.testing.assert_allclose(got.mean, ref.mean, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(got.cov, ref.cov, rtol=1e-8, atol=1e-10 * scale)
        np.testing.assert_allclose(got.kl, ref.kl, rtol=1e-8, atol=1e-12)
        assert got.tempering == ref.tempering


def test_lbfgs_is_refused_by_the_batched_path_and_served_sequentially_by_the_learner():
    s, w, C, S0 = cannon_window(n=60)
    with pytest.raises(ValueError, match="lbfgs"):
        vip_policies(s, w, C, S0, optimizer="lbfgs")
    learner = vip.make_learner("vip-i", context_dim=2, param_dim=2, seed=0, L=2,
                               optimizer="lbfgs", n_opt_iter=5)  # fmt: skip
    plant = plants.make("cannon")
    contexts = plant.sample_contexts(20, np.random.default_rng(0))
    learner.tell(
        contexts, learner.ask(contexts), plant.evaluate(contexts, learner.ask(contexts)).cost
    )
    means, covs = learner.policies(contexts[:3])
    for c, m in zip(contexts[:3], means, strict=True):
        np.testing.assert_allclose(m, learner.policy(c)[0], rtol=1e-12)


class SequentialVIP(VIP):
    """VIP as it was before batching: one reference computation per situation."""

    def _policies(self, S0, s, w, C):
        return HistoryLearner._policies(self, S0, s, w, C)


@pytest.mark.parametrize("name", ["vip-i", "vip-m"])
def test_a_whole_run_is_the_same_batched_or_sequential(name):
    projection = "I" if name == "vip-i" else "M"
    plant = plants.make("cannon")
    kw = dict(context_dim=2, param_dim=2, seed=5, L=3, N=200)
    batched = vip.make_learner(name, **kw)
    sequential = SequentialVIP(projection=projection, **kw)
    a = vip.run_experiment(batched, plant, n_episodes=120, batch_size=10, eval_every=40, seed=1)
    b = vip.run_experiment(sequential, plant, n_episodes=120, batch_size=10, eval_every=40, seed=1)
    # Rounding differences (1e-12 in one policy) feed back through the history and grow
    # over 12 batches; 1e-6 still fails for any difference in the arithmetic itself.
    np.testing.assert_allclose(a.cost, b.cost, rtol=1e-6)
    np.testing.assert_allclose(a.train_cost, b.train_cost, rtol=1e-6)


def test_ask_computes_a_repeated_situation_once_and_draws_in_order():
    learner = vip.make_learner("vip-i", context_dim=1, param_dim=2, seed=0, L=2)
    calls = []
    original = learner._policies

    def counting(S0, *window):
        calls.append(len(S0))
        return original(S0, *window)

    learner._policies = counting
    rng = np.random.default_rng(0)
    contexts = rng.uniform(size=(20, 1))
    params = rng.uniform(size=(20, 2))
    learner.tell(contexts, params, np.sum((params - 0.3) ** 2, axis=1))
    batch = np.array([[0.2], [0.7], [0.2], [0.2], [0.7]])
    drawn = learner.ask(batch)
    assert calls == [2]
    means, covs = learner.policies(np.array([[0.2], [0.7]]))
    replay = vip.make_learner("vip-i", context_dim=1, param_dim=2, seed=0, L=2)
    replay.tell(contexts, params, np.sum((params - 0.3) ** 2, axis=1))
    rng = replay.rng
    expected = [np.clip(means[i] + rng.standard_normal((1, 2)) @ np.linalg.cholesky(covs[i]).T,
                        0, 1)[0] for i in (0, 1, 0, 0, 1)]  # fmt: skip
    np.testing.assert_allclose(drawn, np.array(expected), rtol=1e-12)


def test_an_infeasible_start_gets_more_prior_weight_in_both_paths():
    rng = np.random.default_rng(3)
    pb, theta = random_batch(rng, B=3, N=20, d_s=4, d_w=39, J=0, learn_sigma=False)
    theta[:, pb.N] = -30.0  # alpha ~ e^-30 of sum v: Sigma ~ S, singular (20 samples, D = 43)
    theta[:, pb.N + 1] = -30.0
    assert not np.isfinite(bp.forward(theta, pb).kl).any()
    fixed, steps, _ = bp.feasible_start(theta, pb)
    assert np.isfinite(bp.forward(fixed, pb).kl).all() and (steps > 0).all()
    for b in range(pb.B):
        ref, n = ip.feasible_start(theta[b], pb.problem(b))
        assert np.isfinite(ip.kl(ref, pb.problem(b)))
        assert abs(n - steps[b]) <= 1  # the two formulations round differently at the edge
        np.testing.assert_array_equal(np.delete(ref, pb.N), np.delete(theta[b], pb.N))


@pytest.mark.slow
def test_the_four_link_window_that_broke_the_policy_now_has_one():
    """Regression: a 4-link smoke trial (60 episodes) whose policy at push 9 raised
    ``LinAlgError`` (the carried-over alpha too small for 25 weighted samples in D = 43)."""
    plant = plants.make("four_link", n_forces=16, force_norm=25.0, force_noise=2.5)
    learner = vip.make_learner(
        "vip-i", context_dim=plant.context_dim, param_dim=plant.param_dim, seed=673228719,
        n_act=10, P_z=1e5, learn_sigma=False, init_action_var=0.05,
    )  # fmt: skip
    vip.run_experiment(learner, plant, n_episodes=60, batch_size=30, eval_every=30, n_eval=4,
                       seed=1136656250)  # fmt: skip
    # The window is degenerate, so the path (and whether a repair was needed at push 9)
    # depends on rounding, e.g. on BLAS's thread count; what must hold is a policy.
    mean, cov = learner.policy(plant.forces[9])
    means, covs = learner.policies(plant.forces)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(means)) and np.all(np.isfinite(covs))
    for c in [cov, *covs]:
        safe_cholesky(c)  # sampleable (with the logged jitter where rounding made it singular)
    draws = learner.ask(plant.forces)
    assert draws.shape == (16, plant.param_dim) and np.all(np.isfinite(draws))


@pytest.mark.slow
def test_a_needle_covariance_of_the_literal_target_weights_does_not_stop_the_trial():
    """Regression: Cannon, ``target_weights="v"``: at the evaluation after 300 episodes
    one I-projection ended on weights concentrated on one sample (eigenvalues of Sigma
    down to 1e-18), and recomputing the model there raised ``LinAlgError``; the model is
    now read from the state that accepted the point."""
    plant = plants.make("cannon")
    learner = vip.make_learner("vip-i", context_dim=2, param_dim=2, seed=3957305396,
                               n_act=5, P_z=10, target_weights="v")  # fmt: skip
    curve = vip.run_experiment(learner, plant, n_episodes=300, batch_size=10, eval_every=50,
                               n_eval=20, seed=368933729)  # fmt: skip
    assert np.all(np.isfinite(curve.cost)) and curve.episodes[-1] == 300


def test_the_barzilai_borwein_rule_needs_fewer_evaluations_on_an_ill_conditioned_quadratic():
    """The reason "bb" exists: on curvatures spread over four decades, its first trial is
    accepted more often than the doubled step, and it ends lower in the same 10 steps."""
    rng = np.random.default_rng(5)
    B, n = 8, 12
    problem = _Quadratic(10.0 ** rng.uniform(-2, 2, size=(B, n)), rng.normal(size=(B, n)))
    theta0 = rng.normal(size=(B, n))
    out = {}
    for rule in ("double", "bb"):
        out[rule] = [
            problem.sequential(theta0[b], b, n_iter=10, line_search=rule) for b in range(B)
        ]
    evals = {rule: sum(r.n_evals for r in runs) for rule, runs in out.items()}
    assert evals["bb"] < evals["double"]
    assert np.median([r.value for r in out["bb"]]) < np.median([r.value for r in out["double"]])


def test_barzilai_borwein_falls_back_where_no_positive_curvature_was_seen():
    s = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    y = np.array([[2.0, 0.0], [-1.0, 0.0], [0.0, 0.0]])
    t = barzilai_borwein(s, y, fallback=np.array([7.0, 7.0, 7.0]))
    np.testing.assert_array_equal(t, [0.5, 7.0, 7.0])
    assert barzilai_borwein(s[1], y[1], fallback=3.0) == 3.0
