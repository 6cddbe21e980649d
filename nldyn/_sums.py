"""numpy's summation, compiled: sums and means in numba functions that equal numpy's to the bit.

``np.sum`` and ``np.mean`` of float64 arrays add by pairwise summation (numpy's ``pairwise_sum``: blocks of at most
128 elements summed in eight interleaved accumulators, larger ranges split in two at a multiple of 8), not by a
running sum; a compiled loop that adds one element after another gives other last bits. The analysers' compiled
statistics (the exponent's standard error, say) call :func:`pairwise_sum` where the numpy code they replace
called ``np.mean``, so that every result stays the same to the bit (tests/test_sums.py checks it against numpy
for every length up to 403, the edges of the blocks among them, and six longer ones up to 615,241).
"""

from __future__ import annotations

import numpy as np
from numba import njit

BLOCK = 128
"""numpy's PW_BLOCKSIZE: ranges of at most this many elements are summed without splitting."""


@njit(cache=True)
def _block_sum(a, start, count):
    """numpy's sum of at most BLOCK elements ``a[start:start + count]``: a running sum below 8, else eight
    interleaved accumulators, joined pairwise, and the rest added one by one."""
    if count < 8:
        total = 0.0
        for i in range(start, start + count):
            total += a[i]
        return total
    r0, r1, r2, r3 = a[start], a[start + 1], a[start + 2], a[start + 3]
    r4, r5, r6, r7 = a[start + 4], a[start + 5], a[start + 6], a[start + 7]
    end = count - count % 8
    i = 8
    while i < end:
        j = start + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < count:
        total += a[start + i]
        i += 1
    return total


@njit(inline="always")
def _left_size(count):
    """numpy's split of a range of ``count`` > BLOCK elements: its first half, rounded down to a multiple of 8."""
    half = count // 2
    return half - half % 8


@njit(cache=True)
def pairwise_sum(a, start, count):
    """The sum of ``a[start:start + count]`` (a 1-D float64 array) in numpy's order of additions: a range of more
    than BLOCK elements is the sum of its two halves (the first of ``count // 2`` rounded down to a multiple of 8
    elements), each summed the same way. numpy recurses; this walks the same tree with an explicit stack (a first,
    recursive version crashed the process once loaded from numba's cache)."""
    if count <= BLOCK:
        return _block_sum(a, start, count)
    depth = 64  # each split at least halves the range: 2**64 elements would be needed to fill it
    first, size = np.empty(depth, np.int64), np.empty(depth, np.int64)
    left_done, left_sum = np.zeros(depth, np.bool_), np.empty(depth)
    top = 0
    first[0], size[0] = start, count
    while True:
        if size[top] > BLOCK:  # split: its left half next
            left_done[top] = False
            first[top + 1], size[top + 1] = first[top], _left_size(size[top])
            top += 1
            continue
        value = _block_sum(a, first[top], size[top])
        top -= 1
        while top >= 0 and left_done[top]:  # a right half is done: its parent's sum is done too
            value = left_sum[top] + value
            top -= 1
        if top < 0:
            return value
        half = _left_size(size[top])
        left_done[top], left_sum[top] = True, value
        first[top + 1], size[top + 1] = first[top] + half, size[top] - half
        top += 1


@njit(cache=True)
def mean(a):
    """``np.mean(a)`` of a 1-D float64 array, to the bit (NaN for an empty one)."""
    n = a.shape[0]
    if n == 0:
        return np.nan
    return pairwise_sum(a, 0, n) / n
