"""The indexed binary heap of the exact searches (numba): a heap of node ids ordered by a row of
keys per node, compared lexicographically, with each node's position kept so that a node's key
can be lowered (or raised) in place.

One heap serves every search: Dijkstra (sssp.py) keys the nodes by their distance, a column
of one; BOA* and NAMOA*dr key them by the f = g + h of their first open label (2 or 3 columns).

The arrays: ``heap[:size]`` the nodes, ``pos[node]`` the node's place in it (negative when it
is not in the heap; callers may use values below -1 for their own marks), ``keys[node]`` the
node's key. The functions never allocate and are compiled without reference counting.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, _nrt=False, inline="always")
def key_less(keys, a, b):
    """Is node a's key lexicographically less than node b's?"""
    for d in range(keys.shape[1]):
        if keys[a, d] < keys[b, d]:
            return True
        if keys[a, d] > keys[b, d]:
            return False
    return False


@njit(cache=True, _nrt=False, inline="always")
def sift_up(heap, pos, keys, i):
    """Move the node at place i up to where its (lowered) key belongs."""
    node = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        if not key_less(keys, node, heap[parent]):
            break
        heap[i] = heap[parent]
        pos[heap[i]] = i
        i = parent
    heap[i] = node
    pos[node] = i


@njit(cache=True, _nrt=False, inline="always")
def sift_down(heap, pos, keys, i, size):
    """Move the node at place i down to where its (raised) key belongs."""
    node = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and key_less(keys, heap[child + 1], heap[child]):
            child += 1
        if key_less(keys, heap[child], node):
            heap[i] = heap[child]
            pos[heap[i]] = i
            i = child
        else:
            break
    heap[i] = node
    pos[node] = i


@njit(cache=True, _nrt=False, inline="always")
def push_or_lower(heap, pos, keys, node, size):
    """Insert ``node`` (if not in the heap) or restore the order after its key was lowered.
    Returns the new size."""
    if pos[node] < 0:
        heap[size] = node
        pos[node] = size
        size += 1
    sift_up(heap, pos, keys, pos[node])
    return size


@njit(cache=True, _nrt=False, inline="always")
def pop_top(heap, pos, keys, size):
    """Remove the first node (its ``pos`` becomes -1). Returns the new size."""
    pos[heap[0]] = -1
    size -= 1
    if size > 0:
        heap[0] = heap[size]
        pos[heap[0]] = 0
        sift_down(heap, pos, keys, 0, size)
    return size


# -- keys in heap order (two columns) -----------------------------------------------------------
# The same heap with ``keys[i]`` the key of the node at place i (not of node i): a sift compares
# rows that sit side by side instead of gathering one row per node from all over the array.
# The places, and hence the order of equal keys, are those the functions above give.


@njit(cache=True, _nrt=False, inline="always")
def _less2(a0, a1, b0, b1):
    return a0 < b0 or (a0 == b0 and a1 < b1)


@njit(cache=True, _nrt=False, inline="always")
def sift_up_at(heap, pos, hkeys, i, node, k0, k1):
    """Place ``node`` with key (k0, k1), now at place i or to be, where it belongs above i."""
    while i > 0:
        parent = (i - 1) >> 1
        if not _less2(k0, k1, hkeys[parent, 0], hkeys[parent, 1]):
            break
        heap[i] = heap[parent]
        hkeys[i, 0], hkeys[i, 1] = hkeys[parent, 0], hkeys[parent, 1]
        pos[heap[i]] = i
        i = parent
    heap[i] = node
    hkeys[i, 0], hkeys[i, 1] = k0, k1
    pos[node] = i


@njit(cache=True, _nrt=False, inline="always")
def sift_down_at(heap, pos, hkeys, i, node, k0, k1, size):
    """Place ``node`` with key (k0, k1), to be at place i, where it belongs below i."""
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _less2(hkeys[child + 1, 0], hkeys[child + 1, 1], hkeys[child, 0], hkeys[child, 1]):
            child += 1
        if _less2(hkeys[child, 0], hkeys[child, 1], k0, k1):
            heap[i] = heap[child]
            hkeys[i, 0], hkeys[i, 1] = hkeys[child, 0], hkeys[child, 1]
            pos[heap[i]] = i
            i = child
        else:
            break
    heap[i] = node
    hkeys[i, 0], hkeys[i, 1] = k0, k1
    pos[node] = i


@njit(cache=True, _nrt=False, inline="always")
def push_or_lower2(heap, pos, hkeys, node, k0, k1, size):
    """:func:`push_or_lower` with the node's new key (k0, k1) and keys in heap order."""
    i = pos[node]
    if i < 0:
        i = size
        size += 1
    sift_up_at(heap, pos, hkeys, i, node, k0, k1)
    return size


@njit(cache=True, _nrt=False, inline="always")
def raise_top2(heap, pos, hkeys, k0, k1, size):
    """The first node's key rises to (k0, k1): :func:`sift_down` from the top."""
    sift_down_at(heap, pos, hkeys, 0, heap[0], k0, k1, size)


@njit(cache=True, _nrt=False, inline="always")
def pop_top2(heap, pos, hkeys, size):
    """:func:`pop_top` with keys in heap order. Returns the new size."""
    pos[heap[0]] = -1
    size -= 1
    if size > 0:
        sift_down_at(heap, pos, hkeys, 0, heap[size], hkeys[size, 0], hkeys[size, 1], size)
    return size
