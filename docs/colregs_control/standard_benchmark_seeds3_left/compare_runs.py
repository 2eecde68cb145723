"""Pair two encounter-benchmark runs.csv files run by run (every controller):

    python compare_runs.py BEFORE/runs.csv AFTER/runs.csv

Per (behaviour, algorithm): runs, runs whose smallest distance changed, D_s violations
(ds_violations > 0) and collisions before -> after, mean final deviation; then the runs whose
violation or collision changed."""
import csv,sys,collections
def load(p): return {r['run_id']:r for r in csv.DictReader(open(p))}
a,b=load(sys.argv[1]),load(sys.argv[2])
c=collections.defaultdict(collections.Counter)
ch=[]
for k,r in b.items():
    o=a[k]; key=(r['behaviour'],r['algorithm'])
    c[key]['runs']+=1
    c[key]['viol_before']+=int(o['ds_violations'])>0
    c[key]['viol_after']+=int(r['ds_violations'])>0
    c[key]['coll_before']+=o['collision']=='True'
    c[key]['coll_after']+=r['collision']=='True'
    c[key]['dev_before']+=float(o['final_deviation_nm']); c[key]['dev_after']+=float(r['final_deviation_nm'])
    if abs(float(o['min_distance_nm'])-float(r['min_distance_nm']))>1e-6:
        c[key]['changed']+=1
        if (int(o['ds_violations'])>0)!=(int(r['ds_violations'])>0) or (o['collision']!=r['collision']):
            ch.append((key,r['situation'],r['seed'],float(o['min_distance_nm']),float(r['min_distance_nm'])))
for k in sorted(c):
    v=c[k]; n=v['runs']
    print(f"{k[0]:12} {k[1]:11} runs={n} changed={v['changed']:3} viol {v['viol_before']:3}->{v['viol_after']:3} coll {v['coll_before']:2}->{v['coll_after']:2} dev {v['dev_before']/n:.2f}->{v['dev_after']/n:.2f}")
for x in sorted(ch): print(x)
