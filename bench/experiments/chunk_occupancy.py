#!/usr/bin/env python3
# Experiment (2026-12-25, docs/performance.md, "grad_h's dh/dx force over recorded chunks"): how
# full the lane passes' chunks are for each pair range, from a particle snapshot (VTP) of a 2-D
# run. Each particle's neighbours b > a within max(2 h_ab, h0) + skin (the listed range, H = 2
# h_ab) are cut into chunks of up to four consecutive indices, from each run's start, as
# core/lane_pair_pass.h does; for the short (r < h_ab), cohesive (r < 2 h_ab) and pilot (r < h0)
# ranges it prints the pairs and the chunks with a pair in range per particle, and the lanes a
# chunk uses. Pure Python (O(N^2)); for the paper's 900 particles a few seconds.
#   build/app/sphdrop run examples/fig1-adke-d3.json --out /tmp/snap --set time.steps=4000 \
#     --set output.frames=false --set output.snapshot_every=4000
#   python3 bench/experiments/chunk_occupancy.py /tmp/snap/particles/particles_00004000.vtp
# Arguments: SNAPSHOT [H0=2.25] [SKIN=0.225] (fig1-adke-d3: h0 = 3 x 0.75, skin 0.3 x 0.75).
import re, sys, math
t=open(sys.argv[1]).read()
def arr(name):
    m=re.search(r'Name="%s"[^>]*>(.*?)</DataArray>'%name, t, re.S)
    return [float(v) for v in m.group(1).split()]
h=arr("smoothing_length"); pts=arr("Points"); n=len(h)
x=[(pts[3*i],pts[3*i+1]) for i in range(n)]
h0 = float(sys.argv[2]) if len(sys.argv) > 2 else 2.25
skin = float(sys.argv[3]) if len(sys.argv) > 3 else 0.225
res={k:[0,0] for k in ("short","cohesive","pilot")}
for a in range(n):
    listed=[]; status={}
    for b in range(a+1,n):
        r=math.hypot(x[a][0]-x[b][0],x[a][1]-x[b][1]); hab=0.5*(h[a]+h[b])
        if r<max(2*hab,h0)+skin:
            listed.append(b); status[b]=(r<hab, r<2*hab, r<h0)
    j=0
    while j<len(listed):
        b0=listed[j]; L=1
        while L<4 and j+L<len(listed) and listed[j+L]==b0+L: L+=1
        for idx,k in enumerate(("short","cohesive","pilot")):
            c=sum(1 for i in range(L) if status[b0+i][idx])
            if c: res[k][0]+=1; res[k][1]+=c
        j+=L
for k,(c,p) in res.items(): print(k, "pairs/particle %.1f chunks/particle %.1f lanes used %.2f"%(p/n, c/n, p/c))
print("h range %.3f %.3f"%(min(h),max(h)))
