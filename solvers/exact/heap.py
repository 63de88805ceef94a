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
