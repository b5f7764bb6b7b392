#!/usr/bin/env python3
# Experiment (2026-12-25, docs/performance.md, "Cluster pairs"): would the density pass gain
# from a cluster-pair kernel (GROMACS's non-bonded scheme: Pall & Hess, Comput. Phys. Commun.
# 184 (2013) 2641), in which a cluster of I particles meets a cluster of J in I vectors of J
# lanes, both sides' sums kept in registers? Its arithmetic runs on every lane of every cluster
# pair in the list, in range or not, so what decides it is the fraction of those lanes that are
# pairs within the cohesive range H_ab = 2 h_ab (the pass's pairs). This counts it from a 2-D
# snapshot, against the engine's chunks (up to four consecutive neighbours, core/lane_pair_pass.h).
#   clusters by index: particles cI .. cI + I - 1 (the lattice order the engine keeps)
#   clusters by Morton order: the same after sorting the particles on a Z curve of their cells
# A cluster pair (ci <= cj) is listed when their bounding boxes are closer than
# max(H) + skin, with max(H) = 2 (hmax_i + hmax_j) / 2; "with a pair" counts only the listed
# cluster pairs that hold at least one pair within H (the least a kernel could evaluate).
# vectors = the 4-double (or 8-float) vectors of kernel arithmetic: the square root and the
# division of the kernel stage, which bound the engine's pass (docs/performance.md), run once
# per vector; the engine runs them on every listed chunk, the cluster kernel on every listed
# cluster pair, so "vectors / engine's" compares the listed ones.
#   build/app/sphdrop run examples/fig1-adke-d3.json --out /tmp/snap --set time.steps=4000 \
#     --set output.frames=false --set output.snapshot_every=4000
#   python3 bench/experiments/cluster_occupancy.py /tmp/snap/particles/particles_00004000.vtp
# Arguments: SNAPSHOT [SKIN=0.225] (fig1-adke-d3: 0.3 x 0.75).
import re, sys
import numpy as np

text = open(sys.argv[1]).read()
skin = float(sys.argv[2]) if len(sys.argv) > 2 else 0.225


def array(name):
    m = re.search(r'Name="%s"[^>]*>(.*?)</DataArray>' % name, text, re.S)
    return np.array([float(v) for v in m.group(1).split()])


h = array("smoothing_length")
x = array("Points").reshape(-1, 3)[:, :2]
n = len(h)
dx = x[:, None, :] - x[None, :, :]
r = np.sqrt((dx ** 2).sum(-1))
H = h[:, None] + h[None, :]  # 2 h_ab
upper = np.triu(np.ones((n, n), bool), 1)
in_H = (r < H) & upper
pairs = int(in_H.sum())
print("%d particles, %d pairs within H (each once), %.1f a particle" % (n, pairs, pairs / n))

# the engine: each a's listed b > a (within H + skin), cut into runs of up to 4 consecutive
chunks = listed_chunks = 0
for a in range(n):
    listed = np.nonzero((r[a] < H[a] + skin) & upper[a])[0]
    j = 0
    while j < len(listed):
        b0 = listed[j]
        L = 1
        while L < 4 and j + L < len(listed) and listed[j + L] == b0 + L:
            L += 1
        listed_chunks += 1
        if in_H[a, listed[j:j + L]].any():
            chunks += 1
        j += L
print("engine: %d listed chunks (its kernel stage runs on each), %d with a pair in H; "
      "%.2f and %.2f pairs a 4-lane vector (occupancy %.0f %% and %.0f %%)"
      % (listed_chunks, chunks, pairs / listed_chunks, pairs / chunks,
         100 * pairs / (4 * listed_chunks), 100 * pairs / (4 * chunks)))


def morton(points, cell):
    ij = np.floor((points - points.min(0)) / cell).astype(np.int64)
    code = np.zeros(len(points), np.int64)
    for bit in range(16):
        code |= ((ij[:, 0] >> bit) & 1) << (2 * bit)
        code |= ((ij[:, 1] >> bit) & 1) << (2 * bit + 1)
    return np.argsort(code, kind="stable")


def clusters(order, I, J, lane_width):
    """Occupancy of I x J cluster pairs over the particle order `order`."""
    def boxes(size):
        groups = [order[k:k + size] for k in range(0, n, size)]
        lo = np.array([x[g].min(0) for g in groups])
        hi = np.array([x[g].max(0) for g in groups])
        hmax = np.array([h[g].max() for g in groups])
        return groups, lo, hi, hmax
    gi, lo_i, hi_i, hm_i = boxes(I)
    gj, lo_j, hi_j, hm_j = boxes(J)
    rank = np.empty(n, np.int64)
    rank[order] = np.arange(n)
    listed = with_pair = 0
    for ci, g in enumerate(gi):
        gap = np.maximum(0.0, np.maximum(lo_j - hi_i[ci], lo_i[ci] - hi_j))
        dist = np.sqrt((gap ** 2).sum(-1))
        near = dist < hm_i[ci] + hm_j + skin
        first = rank[g].min()
        for cj in np.nonzero(near)[0]:
            if rank[gj[cj]].max() < first:  # each pair of particles once: j's from i's on
                continue
            listed += 1
            sub = in_H[np.ix_(g, gj[cj])] | in_H[np.ix_(gj[cj], g)].T
            # within one cluster pair, a pair counts once (the mask of a < b)
            a_rank = rank[g][:, None]
            b_rank = rank[gj[cj]][None, :]
            with_pair += bool((sub & (a_rank < b_rank)).any())
    lanes_listed = listed * I * J
    lanes_used = with_pair * I * J
    return (listed, with_pair, pairs / lanes_listed, pairs / lanes_used,
            lanes_listed / lane_width / listed_chunks)


print("%-22s %-9s %9s %12s %18s %18s %16s" % ("clusters", "I x J", "listed", "with a pair",
                                               "occupancy listed", "with a pair only",
                                               "vectors / engine's"))
index_order = np.arange(n)
for name, order in (("by index", index_order), ("Morton, cell 1.5", morton(x, 1.5)),
                    ("Morton, cell 0.75", morton(x, 0.75))):
    for I, J, width in ((4, 4, 4), (4, 8, 8), (8, 8, 8), (2, 4, 4)):
        listed, with_pair, occ, occ_pair, vectors = clusters(order, I, J, width)
        print("%-22s %-9s %9d %12d %17.0f%% %17.0f%% %16.2f"
              % (name, "%d x %d" % (I, J), listed, with_pair, 100 * occ, 100 * occ_pair,
                 vectors))
