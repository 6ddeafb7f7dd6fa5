"""Exact shortest tour by Held–Karp dynamic programming, vectorised over subsets (≤ 16 nodes)."""

from __future__ import annotations

import numpy as np


def held_karp(D: np.ndarray, closed: bool = True) -> tuple[float, list[int]]:
    """Shortest tour through every node, starting at node 0 (back to it when ``closed``).

    ``dp[S, k]``: shortest path from node 0 through the set S of other nodes ending at k ∈ S,
    filled by subset size ("pull": dp[S, k] = min over j of dp[S − k, j] + D[j, k]).
    """
    D = np.asarray(D, dtype=float)
    n = len(D)
    if n <= 1:
        return 0.0, list(range(n))
    m = n - 1
    if m > 15:
        raise ValueError("held_karp is for at most 16 nodes")
    full = 1 << m
    dp = np.full((full, m), np.inf)
    parent = np.full((full, m), -1, dtype=np.int64)
    for k in range(m):
        dp[1 << k, k] = D[0, k + 1]
    masks = np.arange(full)
    size = np.array([bin(s).count("1") for s in range(full)])
    inner = D[1:, 1:]
    for s in range(2, m + 1):
        layer = masks[size == s]
        for k in range(m):
            sel = layer[(layer >> k) & 1 == 1]
            prev = sel ^ (1 << k)
            cand = dp[prev] + inner[:, k][None, :]
            j = np.argmin(cand, axis=1)
            dp[sel, k] = cand[np.arange(len(sel)), j]
            parent[sel, k] = j
    last = dp[full - 1] + (D[1:, 0] if closed else 0.0)
    k = int(np.argmin(last))
    length = float(last[k])
    order, mask = [], full - 1
    while k >= 0:
        order.append(k + 1)
        k, mask = int(parent[mask, k]), mask ^ (1 << k)
    return length, [0, *order[::-1]]
