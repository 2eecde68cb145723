"""Random-target D_s violations of G against NG, per seed, with a bootstrap 95 % interval of the
ratio (runs resampled, 4000 draws, seeded).

    python ratio.py G_runs.csv[,more.csv] NG_runs.csv[,more.csv]
"""
import csv,sys,numpy as np
def load(arg):
    d={}
    for f in arg.split(","):
        for r in csv.DictReader(open(f)):
            if r["behaviour"]!="random": continue
            d[(r["situation"],int(r["seed"]))]=float(r["min_distance_nm"])
    return d
G=load(sys.argv[1]); N=load(sys.argv[2])
keys=sorted(set(G)&set(N))
g=np.array([G[k]<1 for k in keys]); n=np.array([N[k]<1 for k in keys])
seeds=sorted({k[1] for k in keys})
print(f"{len(keys)} runs, {len(seeds)} seeds: G {g.sum()} ({g.mean():.1%}), NG {n.sum()} ({n.mean():.1%}), ratio {g.sum()/n.sum():.2f}")
print("per seed G/NG:", " ".join(f"s{s}:{sum(g[i] for i,k in enumerate(keys) if k[1]==s)}/{sum(n[i] for i,k in enumerate(keys) if k[1]==s)}" for s in seeds))
rng=np.random.default_rng(0); idx=np.arange(len(keys)); rs=[]
for _ in range(4000):
    b=rng.choice(idx,len(idx)); rs.append(g[b].sum()/max(n[b].sum(),1))
print("bootstrap 95%% CI of the ratio: %.2f-%.2f"%tuple(np.percentile(rs,[2.5,97.5])))
both=sum(g&n); print(f"G only {sum(g&~n)}, NG only {sum(n&~g)}, both {both}")
