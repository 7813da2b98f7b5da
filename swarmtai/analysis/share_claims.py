"""The claims about shares of runs (``paper.toml``'s ``share_of_runs`` and ``more_often``
kinds): a method's share of runs at a threshold against the paper's count, by the exact
binomial test, and one method reaching a threshold more often than another, by Fisher's exact
test, each with its interval and power (:mod:`swarmtai.analysis.claim_tests` holds the other
kinds and picks the test).
"""

from __future__ import annotations

import numpy as np

from swarmtai.analysis.checks import CONTRADICTED, HOLDS, INCONCLUSIVE, Check, given
from swarmtai.analysis.evidence import (
    ADEQUATE_POWER,
    LARGE_SHARE_SHIFT,
    share_interval,
    share_power,
)
from swarmtai.analysis.fitness import highest_fitness
from swarmtai.analysis.paper import PaperClaim
from swarmtai.runs.read import Run


def fisher_power(share_a: float, share_b: float, n_a: int, n_b: int, alpha: float) -> float:
    """The chance that the one-sided Fisher exact test (A's share above B's) rejects at
    ``alpha`` when the true shares are ``share_a`` and ``share_b`` (summed exactly over the
    (n_a + 1)(n_b + 1) outcomes)."""
    from scipy.stats import binom, fisher_exact

    total = 0.0
    for ka in range(n_a + 1):
        for kb in range(n_b + 1):
            test = fisher_exact([[ka, n_a - ka], [kb, n_b - kb]], alternative="greater")
            if test.pvalue < alpha:
                total += binom.pmf(ka, n_a, share_a) * binom.pmf(kb, n_b, share_b)
    return float(total)


def more_often(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    """A claim that the first method reaches ``threshold`` in a larger share of its runs than
    the second (its highest post-evaluated fitness): one-sided Fisher exact tests each way; the
    power is to find a share LARGE_SHARE_SHIFT above the second method's."""
    from scipy.stats import fisher_exact

    threshold, alpha = given(claim.threshold), given(claim.alpha)
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    ka = int((highest_fitness(ra) >= threshold).sum())
    kb = int((highest_fitness(rb) >= threshold).sum())
    na, nb = len(ra), len(rb)
    table = [[ka, na - ka], [kb, nb - kb]]
    p_more = float(fisher_exact(table, alternative="greater").pvalue)
    p_less = float(fisher_exact(table, alternative="less").pvalue)
    least = float(fisher_exact([[na, 0], [0, nb]], alternative="greater").pvalue)
    base = kb / nb
    power = fisher_power(min(1.0, base + LARGE_SHARE_SHIFT), base, na, nb, alpha)
    if p_more < alpha:
        verdict, why = HOLDS, ""
    elif p_less < alpha:
        verdict, why = CONTRADICTED, f"{b} reaches it in more runs"
    else:
        verdict = INCONCLUSIVE
        why = (
            f"underpowered: no outcome of this design reaches p < {alpha:g} (smallest {least:.3g})"
            if least >= alpha
            else f"underpowered: {power:.0%} power to find a share {LARGE_SHARE_SHIFT:.0%} "
            f"above {b}'s {base:.0%}"
            if power < ADEQUATE_POWER
            else "the shares do not differ at this level"
        )
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{a}: {ka} of {na} runs at >= {threshold:g}; {b}: {kb} of {nb}",
        verdict,
        "one-sided Fisher exact test",
        p_more,
        why=why,
        smallest_p=least,
        power=power,
    )


def share_of_runs(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    from scipy.stats import binomtest

    threshold, share = given(claim.threshold), given(claim.paper_share)
    alpha = given(claim.alpha)
    highest = highest_fitness(groups[0])
    hits = highest < threshold if claim.below else highest >= threshold
    k, n = int(hits.sum()), len(highest)
    p = float(binomtest(k, n, share).pvalue)
    interval = share_interval(k, n)
    power = share_power(share, n, alpha)
    if p < alpha:
        verdict, why = CONTRADICTED, f"the share's interval excludes the paper's {share:.0%}"
    elif power >= ADEQUATE_POWER:
        verdict, why = HOLDS, ""
    else:
        verdict = INCONCLUSIVE
        why = (
            f"underpowered: {power:.0%} power to tell {share:.0%} from a share "
            f"{LARGE_SHARE_SHIFT:.0%} away; the interval [{interval[0]:.2f}, {interval[1]:.2f}] "
            "admits both"
        )
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{k} of {n} runs ({k / n:.0%})",
        verdict,
        f"binomial test against {share:.0%}",
        p,
        why=why,
        interval=interval,
        smallest_p=min(float(binomtest(j, n, share).pvalue) for j in (0, n)),
        power=power,
    )
