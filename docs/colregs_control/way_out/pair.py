"""Pair two benchmark runs files run by run: the runs cleared of a D_s violation and the runs
newly inside D_s (by family), collisions (< 0.1 nm) and the mean smallest distance.

    python pair.py BEFORE.csv[,more.csv] AFTER.csv[,more.csv]
"""
import csv,sys,collections
def load(arg):
    d={}
    for f in arg.split(","):
        for r in csv.DictReader(open(f)):
            d[(r["situation"],r["behaviour"],int(r["seed"]),r["family"],r["algorithm"])]=float(r["min_distance_nm"])
    return d
A=load(sys.argv[1]); B=load(sys.argv[2])
keys=sorted(set(A)&set(B))
fixed=[k for k in keys if A[k]<1<=B[k]]; broke=[k for k in keys if B[k]<1<=A[k]]
cf=collections.Counter(k[3] for k in fixed); cb=collections.Counter(k[3] for k in broke)
print(len(keys),"fixed",len(fixed),dict(cf),"broke",len(broke),dict(cb))
ca=sum(A[k]<0.1 for k in keys); cbb=sum(B[k]<0.1 for k in keys); print("collisions",ca,"->",cbb)
import numpy as np
print("mean min distance %.3f -> %.3f"%(np.mean([A[k] for k in keys]),np.mean([B[k] for k in keys])))
