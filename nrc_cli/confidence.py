"""How sure a claim is: one-sided confidence bounds on what a claim is about, the seeds (or
trials, or km) that would settle it, and the verdict they give.

A claim ``metric <= X`` holds when the upper confidence bound of its statistic is at most X,
fails when the estimate itself is above X, and is unresolved in between: the estimate is on
the claim's side, its bound is not. ``>=`` is the mirror image with the lower bound. The bound
is one-sided at the claim's confidence (0.95 unless the claim or its suite says otherwise), per
claim: of twenty claims that hold at 0.95, one may hold by luck.

The unit of replication is what the seed draws (the training run and the rooms, roads,
targets and noise the seed makes), so a claim over seeds is judged over the per-seed values,
and trials are pooled only within what one seed fixes. Which bound applies:

- ``t``: the mean over seeds, by Student's t on the scale where per-seed values are near-normal
  (:func:`scale_for`): ``log`` for a positive quantity (an error, a time: its geometric mean),
  ``logit`` for a rate in (0, 1) (the rate whose logit is the mean logit), ``linear`` for the
  margins of a claim paired by seed with another measurement and for anything else. A t-bound
  on the raw values would under-cover skewed errors and rates near 1 (77-91% at a nominal 95%
  over 3-10 seeds); on its scale it keeps its level.
- ``binomial``: a rate over the trials one seed fixes (a single-seed experiment whose claim
  says how many trials: ``trials:``), by the Clopper-Pearson interval
  (``scipy.stats.binomtest``), which keeps its level at every rate; Wilson's dips below it near
  0 and 1, where the suite's rates are.
- ``poisson``: a count per km (or second), pooled over every seed and km, by the exact
  (Garwood) bound on the pooled count (``scipy.stats.chi2``).
- ``exact``: a claim about every seed (``over: all``, a minimum that must be at least X, a
  maximum at most X) or every trial (a rate at 1 or 0, a count at 0): a statement about the
  runs made, judged exactly; no interval can clear a bound at 0 or 1.
- ``none``: a median of seeds, one seed of a learning method, and anything else that is not an
  estimate with a bound: judged as the numbers fall, said to carry no confidence statement.

No verdict rests on a margin a different machine could undo: the same seeds differ in their
last bits between CPUs (BLAS kernels chosen at run time), which a learning run amplifies (0.5%
measured on specialised learning's mean error); a learned claim whose estimate is within
:data:`ROUNDING` of its threshold is unresolved, whatever its bound says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import stats

#: The confidence of a claim that does not state one, nor its suite.
DEFAULT_CONFIDENCE = 0.95

#: The power with which :func:`needed` says how many seeds (trials, km) would resolve a claim.
POWER = 0.8

#: The relative margin under which a learned claim's verdict could differ on another machine
#: (twice the 0.5% measured between two CPUs on the same seeds).
ROUNDING = 0.01

#: The bound methods (``Verdict.method``), as the JSON and the tables name them.
METHODS = ("t", "binomial", "poisson", "exact", "none")

#: A metric's kind by its name (the unit is in the name): rates, counts per distance or time.
_RATE_WORDS = ("rate", "fraction", "autonomy", "within_")
_COUNT_SUFFIXES = {"_per_km": "km_driven"}


def side_of(op: str) -> str:
    """The bound a claim needs: ``upper`` for ``lt``/``le`` (the statistic is at most X), else ``lower``."""
    return "upper" if op in ("lt", "le") else "lower"


def is_rate(metric: str) -> bool:
    """A metric that is a fraction of trials (its name says rate, fraction, autonomy or within_)."""
    return any(w in metric for w in _RATE_WORDS)


def exposure_of(metric: str) -> str | None:
    """The metric that a count per distance is per (``interventions_per_km``: ``km_driven``)."""
    return next((e for suffix, e in _COUNT_SUFFIXES.items() if metric.endswith(suffix)), None)


def scale_for(metric: str, values: np.ndarray, requested: str = "auto") -> str:
    """The scale on which per-seed values are near-normal: ``logit`` for a rate strictly inside
    (0, 1), ``log`` for a positive quantity, else ``linear``; ``requested`` (a claim's
    ``scale:``) when it fits the values. A value at 0 or 1 leaves a rate linear (its logit is
    infinite), a value at or below 0 a quantity linear."""
    inside = bool(np.all((values > 0) & (values < 1)))
    positive = bool(np.all(values > 0))
    if requested == "auto":
        requested = "logit" if is_rate(metric) else "log"
    if requested == "logit" and inside:
        return "logit"
    if requested == "log" and positive:
        return "log"
    return "linear"


_TO = {"linear": lambda x: x, "log": np.log, "logit": lambda x: np.log(x / (1 - x))}
_FROM = {"linear": lambda y: y, "log": np.exp, "logit": lambda y: 1 / (1 + np.exp(-y))}


def centre(values: np.ndarray, scale: str) -> float:
    """The mean on ``scale``, back in the metric's units (log: the geometric mean)."""
    return float(_FROM[scale](np.mean(_TO[scale](values))))


def t_bound(values: np.ndarray, side: str, confidence: float, scale: str = "linear") -> float | np.ndarray | None:
    """The one-sided Student-t bound at ``confidence`` of the mean of ``values`` (along their
    last axis: one bound per row of a 2-D array) on ``scale``, in the metric's units; None for
    fewer than two values."""
    y = _TO[scale](np.asarray(values, float))
    n = y.shape[-1]
    if n < 2:
        return None
    half = stats.t.ppf(confidence, n - 1) * y.std(axis=-1, ddof=1) / math.sqrt(n)
    bound = _FROM[scale](y.mean(axis=-1) + half if side == "upper" else y.mean(axis=-1) - half)
    return float(bound) if np.ndim(bound) == 0 else bound


def mean_interval(metric: str, values: np.ndarray, confidence: float = DEFAULT_CONFIDENCE) -> tuple[float, float]:
    """The two-sided t-interval at ``confidence`` of the mean of ``values`` on the metric's scale
    (:func:`scale_for`: the geometric mean of a positive quantity, the logit mean of a rate), as a
    sweep shows it beside each point's mean ± std; NaN for fewer than two values."""
    values = np.asarray(values, float)
    if values.size < 2:
        return math.nan, math.nan
    scale = scale_for(metric, values)
    tail = (1 + confidence) / 2
    return t_bound(values, "lower", tail, scale), t_bound(values, "upper", tail, scale)


def binomial_bound(k: int, n: int, side: str, confidence: float) -> float:
    """The one-sided Clopper-Pearson bound at ``confidence`` on a rate of ``k`` in ``n`` trials."""
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=2 * confidence - 1, method="exact")
    return float(ci.high if side == "upper" else ci.low)


def poisson_bound(count, exposure, side: str, confidence: float) -> float | np.ndarray:
    """The one-sided exact (Garwood) bound at ``confidence`` on a rate of ``count`` events over
    ``exposure`` (km, seconds); element by element for arrays."""
    count = np.asarray(count)
    if side == "upper":
        bound = stats.chi2.ppf(confidence, 2 * (count + 1)) / 2 / exposure
    else:
        bound = np.where(count > 0, stats.chi2.ppf(1 - confidence, 2 * np.maximum(count, 1)) / 2 / exposure, 0.0)
    return float(bound) if np.ndim(bound) == 0 else bound


def needed_t(values: np.ndarray, threshold: float, confidence: float, scale: str) -> int | None:
    """About how many seeds the observed spread says would put the t-bound on the claim's side
    of ``threshold`` with :data:`POWER`: the smallest n with (t_c + t_power) s / |d| <= sqrt(n),
    d the estimate's margin and s the spread on ``scale``; None when there is no spread to go by."""
    y = _TO[scale](np.asarray(values, float))
    d, s = abs(y.mean() - float(_TO[scale](np.float64(threshold)))), y.std(ddof=1)
    if d == 0 or not s > 0:
        return None

    def enough(n: int) -> bool:
        return n >= 2 and (stats.t.ppf(confidence, n - 1) + stats.t.ppf(POWER, n - 1)) * s / d <= math.sqrt(n)

    return _fewest(enough)


def needed_trials(rate: float, threshold: float, side: str, confidence: float) -> int | None:
    """About how many trials at the observed ``rate`` would put the binomial bound on the
    claim's side of ``threshold`` with :data:`POWER`: the fewest n whose count at the power's
    quantile (a count that n trials reach at least that often) has its bound there."""
    if rate == threshold:
        return None
    q = 1 - POWER if side == "lower" else POWER

    def enough(n: int) -> bool:
        k = int(stats.binom.ppf(q, n, rate))
        return clears("ge" if side == "lower" else "le", binomial_bound(k, n, side, confidence), threshold)

    return _fewest(enough)


def needed_exposure(rate: float, threshold: float, side: str, confidence: float) -> float | None:
    """About how many km (seconds) at the observed ``rate`` would put the Poisson bound on the
    claim's side of ``threshold`` with :data:`POWER` (as :func:`needed_trials`, in steps of a
    tenth of a km)."""
    if rate == threshold:
        return None
    q = 1 - POWER if side == "lower" else POWER

    def enough(tenths: int) -> bool:
        km = tenths / 10
        k = int(stats.poisson.ppf(q, rate * km))
        return clears("ge" if side == "lower" else "le", poisson_bound(k, km, side, confidence), threshold)

    tenths = _fewest(enough)
    return None if tenths is None else tenths / 10


def _fewest(enough, limit: int = 10**8) -> int | None:
    """The smallest n >= 1 for which ``enough(n)`` holds, by doubling then halving (``enough``
    taken as monotone); None past ``limit``."""
    hi = 1
    while not enough(hi):
        hi *= 2
        if hi > limit:
            return None
    lo = hi // 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi


@dataclass(frozen=True)
class Verdict:
    """How a claim was judged: ``method`` (:data:`METHODS`), the one-sided ``bound`` at
    ``confidence`` on its statistic, ``n`` what it rests on (``unit``: seeds, trials, km), and
    ``needed_n``, about how many would resolve it; ``resolved`` is True when the bound is on the
    claim's side (or the method needs none), False when only the estimate is, None when the
    estimate is not (the claim failed); ``why`` says why an estimate on its side is not enough."""

    method: str
    n: float
    unit: str = "seeds"
    confidence: float | None = None
    bound: float | None = None
    needed_n: float | None = None
    scale: str = "linear"
    resolved: bool | None = True
    why: str | None = None


def clears(op: str, value: float, threshold: float) -> bool:
    return {"lt": value < threshold, "le": value <= threshold, "gt": value > threshold, "ge": value >= threshold}[op]


def within_rounding(estimate: float, threshold: float) -> bool:
    """Whether ``estimate`` is closer to ``threshold`` than another machine's rounding could move it."""
    return estimate != threshold and abs(estimate - threshold) <= ROUNDING * max(abs(threshold), abs(estimate))


def judge(
    metric: str,
    op: str,
    over: str | None,
    m: np.ndarray,
    b: np.ndarray,
    paired: bool,
    *,
    confidence: float = DEFAULT_CONFIDENCE,
    scale: str = "auto",
    exposure: np.ndarray | None = None,
    trials: int | None = None,
    learns: bool = True,
) -> tuple[float, float, bool, Verdict]:
    """(estimate, threshold, passed, verdict) of one bound of a claim over finite per-seed
    measurements ``m`` and per-seed thresholds ``b`` (one seed: arrays of one). ``over`` is the
    statistic over the seeds (None for one seed); ``paired``: ``b`` varies by seed (a claim
    against another multi-seed experiment or another metric of this one), so the claim is
    about the per-seed margins m - b. ``exposure``: each seed's km (or seconds) for a count per
    km; ``trials``: how many trials a single seed's rate is over."""
    n, side = m.size, side_of(op)
    margin = m - b
    if n == 1:
        over = None
    if over == "all" or (over == "min" and side == "lower") or (over == "max" and side == "upper"):
        worst = int(np.argmax(margin) if side == "upper" else np.argmin(margin))
        estimate, threshold = float(m[worst]), float(b[worst])
        passed = all(clears(op, x, y) for x, y in zip(m, b, strict=True))
        return _rounded(estimate, threshold, passed, Verdict("exact", n, why="every seed"), learns)
    if over in ("median", "min", "max"):
        f = {"median": np.median, "min": np.min, "max": np.max}[over]
        estimate = float(f(m))
        threshold = estimate - float(f(margin)) if paired else float(b[0])
        passed = clears(op, float(f(margin)), 0.0) if paired else clears(op, estimate, threshold)
        verdict = Verdict("none", n, why=f"{'the median' if over == 'median' else 'an extreme'} of {n} seeds")
        return _rounded(estimate, threshold, passed, verdict, learns)
    if n == 1:
        return _one_seed(metric, op, float(m[0]), float(b[0]), confidence, exposure, trials, learns)
    # the mean over seeds, with a bound
    if paired:
        estimate, threshold = float(m.mean()), float(b.mean())
        passed = clears(op, float(margin.mean()), 0.0)
        bound = threshold + t_bound(margin, side, confidence)
        needed = needed_t(margin, 0.0, confidence, "linear")
        verdict = Verdict("t", n, confidence=confidence, bound=bound, needed_n=needed)
    elif exposure is not None and exposure_of(metric) and float(np.sum(exposure)) > 0:
        threshold = float(b[0])
        count, km = round(float(np.sum(m * exposure))), float(np.sum(exposure))
        estimate = count / km
        passed = clears(op, estimate, threshold)
        bound = poisson_bound(count, km, side, confidence)
        needed = needed_exposure(estimate, threshold, side, confidence)
        verdict = Verdict("poisson", km, "km", confidence, bound, needed)
    else:
        threshold = float(b[0])
        used = scale_for(metric, m, scale)
        estimate = centre(m, used)
        passed = clears(op, estimate, threshold)
        bound = t_bound(m, side, confidence, used)
        needed = needed_t(m, threshold, confidence, used) if _inside(threshold, used) else None
        verdict = Verdict("t", n, confidence=confidence, bound=bound, needed_n=needed, scale=used)
    return _bounded(op, estimate, threshold, passed, verdict, learns)


def _one_seed(metric, op, estimate, threshold, confidence, exposure, trials, learns):
    side = side_of(op)
    passed = clears(op, estimate, threshold)
    every = (is_rate(metric) and ((side == "lower" and threshold >= 1) or (side == "upper" and threshold <= 0))) or (
        exposure_of(metric) is not None and side == "upper" and threshold <= 0
    )
    if every:
        return estimate, threshold, passed, Verdict("exact", 1, why="every trial")
    if trials:
        k = round(estimate * trials)
        bound = binomial_bound(k, trials, side, confidence)
        needed = needed_trials(estimate, threshold, side, confidence)
        verdict = Verdict("binomial", trials, "trials", confidence, bound, needed)
        return _bounded(op, estimate, threshold, passed, verdict, learns)
    if exposure is not None and exposure_of(metric) and exposure[0] > 0:
        count, km = round(estimate * float(exposure[0])), float(exposure[0])
        bound = poisson_bound(count, km, side, confidence)
        needed = needed_exposure(count / km, threshold, side, confidence)
        verdict = Verdict("poisson", km, "km", confidence, bound, needed)
        return _bounded(op, estimate, threshold, passed, verdict, learns)
    why = "1 seed" if learns else "1 seed of a method that does not learn"
    return _rounded(estimate, threshold, passed, Verdict("none", 1, why=why), learns)


def _inside(threshold: float, scale: str) -> bool:
    return scale == "linear" or (scale == "log" and threshold > 0) or (scale == "logit" and 0 < threshold < 1)


def _bounded(op, estimate, threshold, passed, verdict: Verdict, learns: bool):
    """A verdict with a bound: resolved when the bound is on the claim's side too."""
    if not passed:
        return estimate, threshold, False, replace(verdict, resolved=None)
    if verdict.bound is None or not clears(op, verdict.bound, threshold):
        return estimate, threshold, True, replace(verdict, resolved=False)
    return _rounded(estimate, threshold, True, verdict, learns)


def _rounded(estimate, threshold, passed, verdict: Verdict, learns: bool):
    """A learned claim that holds by less than another machine's rounding is unresolved."""
    if not passed:
        return estimate, threshold, False, replace(verdict, resolved=None)
    if learns and within_rounding(estimate, threshold):
        why = f"within the {ROUNDING:.0%} that rounding on another machine could move it"
        return estimate, threshold, True, replace(verdict, resolved=False, why=why)
    return estimate, threshold, True, verdict


# -- how sure a suite is ---------------------------------------------------------------------------
def normalised_margin(op: str, estimate: float, threshold: float) -> float:
    """How far a claim's estimate is on its side of its threshold, per unit of the threshold
    (of the estimate when the threshold is 0), negative on the wrong side, clipped to [-1, 1]:
    a claim more than its threshold away counts as one threshold."""
    scale = abs(threshold) or abs(estimate)
    if scale == 0:
        return 0.0
    margin = (estimate - threshold) / scale * (1 if side_of(op) == "lower" else -1)
    return float(np.clip(margin, -1.0, 1.0))


def iqm_interval(values: np.ndarray, confidence: float = DEFAULT_CONFIDENCE, resamples: int = 2000):
    """The interquartile mean of ``values`` (the mean of their middle half, rliable's statistic)
    and its percentile-bootstrap interval at ``confidence`` (``scipy.stats.bootstrap``, a fixed
    seed: the same values give the same interval): (iqm, low, high), low and high None for
    fewer than two values or no spread."""
    values = np.asarray(values, float)
    iqm = float(stats.trim_mean(values, 0.25))
    if values.size < 2 or np.ptp(values) == 0:
        return iqm, None, None
    ci = stats.bootstrap(
        (values,),
        lambda x, axis: stats.trim_mean(x, 0.25, axis=axis),
        confidence_level=confidence,
        n_resamples=resamples,
        method="percentile",
        rng=np.random.default_rng(0),
    ).confidence_interval
    return iqm, float(ci.low), float(ci.high)
