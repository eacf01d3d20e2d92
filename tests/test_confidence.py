"""Claims with a stated confidence: each bound against textbook values, the coverage of each
default method on simulated seeds of the suite's shapes, and the three verdicts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from nrc_cli import confidence
from nrc_cli.confidence import binomial_bound, judge, needed_exposure, needed_trials, poisson_bound, t_bound


# -- textbook values -------------------------------------------------------------------------------
def test_the_t_bound_is_the_textbook_one():
    # mean 2, s = 1, n = 3: 2 + t(0.95; 2) / sqrt(3), t(0.95; 2) = 2.919986
    assert t_bound(np.array([1.0, 2.0, 3.0]), "upper", 0.95) == pytest.approx(2 + 2.919986 / math.sqrt(3), abs=1e-6)
    assert t_bound(np.array([1.0, 2.0, 3.0]), "lower", 0.975) == pytest.approx(2 - 4.302653 / math.sqrt(3), abs=1e-6)
    # on the log scale: the geometric mean's bound, exp of the logs' bound
    x = np.array([0.5, 1.0, 2.0])
    assert t_bound(x, "upper", 0.95, "log") == pytest.approx(math.exp(t_bound(np.log(x), "upper", 0.95)))
    assert t_bound(np.array([1.0]), "upper", 0.95) is None


def test_the_binomial_bound_is_clopper_pearson():
    # 7 of 10: the two-sided 90% Clopper-Pearson interval is (0.3933, 0.9127)
    assert binomial_bound(7, 10, "lower", 0.95) == pytest.approx(0.39338, abs=1e-4)
    assert binomial_bound(7, 10, "upper", 0.95) == pytest.approx(0.91274, abs=1e-4)
    # every trial of n: the lower bound is (1 - c) ** (1 / n)
    assert binomial_bound(50, 50, "lower", 0.95) == pytest.approx(0.05 ** (1 / 50))
    assert binomial_bound(0, 20, "upper", 0.95) == pytest.approx(1 - 0.05 ** (1 / 20))


def test_the_poisson_bound_is_garwoods():
    # 5 events: the two-sided 95% Garwood interval is (1.6235, 11.6683); 0 events: 2.9957 at 95%
    assert poisson_bound(5, 1.0, "lower", 0.975) == pytest.approx(1.6235, abs=1e-4)
    assert poisson_bound(5, 1.0, "upper", 0.975) == pytest.approx(11.6683, abs=1e-4)
    assert poisson_bound(0, 10.0, "upper", 0.95) == pytest.approx(0.29957, abs=1e-5)
    assert poisson_bound(0, 10.0, "lower", 0.95) == 0.0


def test_what_would_resolve_a_claim():
    # every trial a success: the lower bound clears 0.95 from ln(0.05) / ln(0.95) = 58.4 trials
    assert needed_trials(1.0, 0.95, "lower", 0.95) == 59
    # no event: the upper bound 2.9957 / km is under 0.1 per km from 30 km
    assert needed_exposure(0.0, 0.1, "upper", 0.95) == pytest.approx(30.0)
    # a bigger spread needs more seeds
    few = confidence.needed_t(np.array([0.9, 1.0, 1.1]), 1.5, 0.95, "linear")
    many = confidence.needed_t(np.array([0.5, 1.0, 1.5]), 1.5, 0.95, "linear")
    assert 2 <= few < many


# -- coverage on the suite's shapes ----------------------------------------------------------------
EXPERIMENTS = 2000


@pytest.mark.parametrize("n", [3, 5, 10])
def test_each_default_method_keeps_its_level_on_the_suites_shapes(n):
    """At a nominal 0.95, each default bound covers what it bounds at least 93% of the time over
    2,000 simulated experiments of n seeds (the suite's shapes; the side its claims take)."""
    rng = np.random.default_rng(n)
    normal = rng.normal(2.0, 1.0, (EXPERIMENTS, n))
    assert (t_bound(normal, "upper", 0.95) >= 2.0).mean() >= 0.93
    assert (t_bound(normal, "lower", 0.95) <= 2.0).mean() >= 0.93
    # errors: lognormal per-seed values, the claim an upper bound on their geometric mean
    errors = rng.lognormal(0.0, 1.0, (EXPERIMENTS, n))
    assert (t_bound(errors, "upper", 0.95, "log") >= 1.0).mean() >= 0.93
    assert (t_bound(errors, "lower", 0.95, "log") <= 1.0).mean() >= 0.93
    # on the raw scale the same bound under-covers the mean of skewed errors: why the scale
    assert (t_bound(errors, "upper", 0.95) >= math.exp(0.5)).mean() < 0.9
    # rates near 1: Beta(18, 2) per seed, the claim a lower bound on the rate of the mean logit
    rates = rng.beta(18, 2, (EXPERIMENTS, n))
    centre = special.expit(special.digamma(18) - special.digamma(2))
    assert (t_bound(rates, "lower", 0.95, "logit") <= centre).mean() >= 0.93
    # counts per km, pooled over n seeds of a km each
    counts = rng.poisson(0.5 * n, EXPERIMENTS)
    assert (poisson_bound(counts, float(n), "upper", 0.95) >= 0.5).mean() >= 0.93
    assert (poisson_bound(counts, float(n), "lower", 0.95) <= 0.5).mean() >= 0.93


# -- the verdicts ----------------------------------------------------------------------------------
def seeds(*v):
    return np.array(v, float)


def test_holds_unresolved_and_failed():
    b = seeds(0.75, 0.75, 0.75)
    estimate, _, passed, v = judge("within_2_units", "ge", "mean", seeds(0.88, 0.93, 0.9), b, False)
    assert passed and v.resolved and v.method == "t" and v.scale == "logit" and v.bound > 0.75
    assert estimate == pytest.approx(special.expit(np.mean(special.logit([0.88, 0.93, 0.9]))))
    # on the right side, but not its bound: unresolved, with the seeds that would resolve it
    _, _, passed, v = judge("within_2_units", "ge", "mean", seeds(0.78, 0.93, 0.85), b, False)
    assert passed and v.resolved is False and v.bound < 0.75 and v.needed_n > 3
    # the estimate on the wrong side: failed
    _, _, passed, v = judge("within_2_units", "ge", "mean", seeds(0.5, 0.7, 0.8), b, False)
    assert not passed and v.resolved is None


def test_a_paired_claim_is_bounded_on_its_margins():
    m, b = seeds(0.1, 0.4, 0.0), seeds(0.24, 0.25, 0.24)
    estimate, threshold, passed, v = judge("interventions_per_km", "le", "mean", m, b, True)
    assert estimate == pytest.approx(m.mean()) and threshold == pytest.approx(b.mean()) and passed
    assert v.method == "t" and v.scale == "linear"
    assert v.bound == pytest.approx(b.mean() + t_bound(m - b, "upper", 0.95)) and v.resolved is False


def test_claims_about_every_seed_or_trial_are_exact():
    for over in ("all", "min"):
        _, _, passed, v = judge("success_rate", "ge", over, seeds(1, 1, 1), seeds(1, 1, 1), False)
        assert passed and v.method == "exact" and v.resolved
    _, _, passed, v = judge("success_rate", "ge", None, seeds(1), seeds(1), False)
    assert passed and v.method == "exact" and v.why == "every trial"
    _, _, passed, v = judge("interventions_per_km", "le", "max", seeds(0, 0, 0), seeds(0, 0, 0), False)
    assert passed and v.method == "exact"


def test_descriptive_statistics_carry_no_confidence_statement():
    _, _, passed, v = judge("pos_err_mean_mm", "le", "median", seeds(1, 2, 9), seeds(3, 3, 3), False)
    assert passed and v.method == "none" and v.bound is None and v.resolved
    _, _, passed, v = judge("pos_err_mean_mm", "le", None, seeds(1), seeds(3), False)
    assert passed and v.method == "none" and v.why == "1 seed"


def test_a_rate_over_one_seeds_trials_takes_its_binomial_bound():
    _, _, passed, v = judge("success_rate_50", "ge", None, seeds(1.0), seeds(0.95), False, trials=50)
    assert passed and v.method == "binomial" and v.resolved is False and v.needed_n == 59
    _, _, passed, v = judge("success_rate_50", "ge", None, seeds(1.0), seeds(0.9), False, trials=50)
    assert passed and v.resolved and v.bound == pytest.approx(0.05 ** (1 / 50))


def test_a_count_per_km_takes_the_poisson_bound_on_the_pooled_count():
    m, km = seeds(0.2, 0.0, 0.1), seeds(10, 10, 10)  # 2 + 0 + 1 events over 30 km
    estimate, _, passed, v = judge("crashes_per_km", "le", "mean", m, seeds(1, 1, 1), False, exposure=km)
    assert v.method == "poisson" and v.n == 30 and v.unit == "km" and estimate == pytest.approx(0.1)
    assert v.bound == pytest.approx(poisson_bound(3, 30.0, "upper", 0.95)) and passed and v.resolved


def test_no_learned_verdict_rests_on_a_margin_rounding_could_undo():
    _, _, passed, v = judge("pos_err_mean_mm", "le", "all", seeds(0.996, 0.99), seeds(1, 1), False)
    assert passed and v.resolved is False and "rounding" in v.why
    # a method that does not learn is not amplifying its last bits
    _, _, passed, v = judge("pos_err_mean_mm", "le", "all", seeds(0.996, 0.99), seeds(1, 1), False, learns=False)
    assert passed and v.resolved


# -- how sure a suite is ---------------------------------------------------------------------------
def test_normalised_margins_are_on_the_claims_side_and_clipped():
    assert confidence.normalised_margin("le", 0.5, 1.0) == pytest.approx(0.5)
    assert confidence.normalised_margin("ge", 0.5, 1.0) == pytest.approx(-0.5)
    assert confidence.normalised_margin("le", 1e-12, 1e-3) == pytest.approx(1.0)
    assert confidence.normalised_margin("gt", 768.0, 2.0) == 1.0  # clipped
    assert confidence.normalised_margin("le", 0.0, 0.0) == 0.0


def test_the_interquartile_mean_and_its_bootstrap_interval():
    values = np.array([-0.2, 0.1, 0.3, 0.4, 0.5, 0.9, 1.0, 1.0])
    iqm, low, high = confidence.iqm_interval(values)
    assert iqm == pytest.approx(np.mean(np.sort(values)[2:6]))  # the middle half
    assert low < iqm < high and (iqm, low, high) == confidence.iqm_interval(values)  # seeded: the same
    assert confidence.iqm_interval(np.array([0.3]))[1:] == (None, None)
