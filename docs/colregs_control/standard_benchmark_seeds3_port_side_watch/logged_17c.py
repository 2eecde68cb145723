"""python docs/colregs_control/standard_benchmark_seeds3_port_side_watch/logged_17c.py BENCHDIR OUTROOT: re-run the G runs of a benchmark that fail Rule 17(c) and count, for each failing
target, the port alterations (<= -5 deg of the route) before its closest approach and how many
of those decisions name it in set_aside_for."""
import sys, json, glob, os, csv, math, numpy as np
from navgame.orchestration.studies.encounters import standard_situations
from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
from navgame.orchestration.scenario.model import scenario_from_dict
from navgame.orchestration.runs.run import RunOptions, run_scenario
from navgame.models.compliance import assess_colregs
bench, root = sys.argv[1:3]
sits = {s.name: s for s in standard_situations()}
tot = named = runs = 0
for f in sorted(glob.glob(bench + '/runs/*G-colregs*.json')):
    d = json.load(open(f)); c = d['colregs']['no_port_for_port_side']
    if c['passed'] >= c['applicable']: continue
    runs += 1
    out = os.path.join(root, d['run_id'])
    data = benchmark_scenario(sits[d['situation']].data, BenchmarkConfig(rules=('colregs',)), 'G', d['behaviour'], d['situation'], d['seed'], 'colregs')
    run_scenario(scenario_from_dict(data, d['situation']), d['situation'], out, RunOptions(engine='inprocess', progress=False), overwrite=True)
    rows = list(csv.DictReader(open(out + '/timeseries.csv')))
    col = lambda k: np.array([float(r[k]) for r in rows])
    t = col('time'); on, oe, oc, ov = col('own.north'), col('own.east'), col('own.course'), col('own.speed_over_ground')
    names = sorted({k.rsplit('.', 1)[0] for k in rows[0] if k.endswith('.north') and not k.startswith(('own', 'tracker'))})
    dec = list(csv.DictReader(open(out + '/decisions.csv')))
    for nm in names:
        n, e, cc = col(nm + '.north'), col(nm + '.east'), col(nm + '.course')
        v = np.hypot(np.gradient(n, t), np.gradient(e, t))
        a = assess_colregs(t, on, oe, oc, ov, n, e, cc, np.median(v), 1852.0, own_plan=(oc[0], ov[0]))
        if a.no_port_for_port_side is not False: continue
        rng = np.hypot(n - on, e - oe); first = int(np.searchsorted(t, a.first_time))
        t_close = t[first + int(np.argmin(rng[first:]))]
        label = nm.split('_')[0]
        port = [r for r in dec if float(r['alteration_deg']) <= -5.0 and float(r['time_s']) <= t_close]
        hit = [r for r in port if label in r['set_aside_for'].split(';')]
        tot += len(port); named += len(hit)
        print(d['run_id'], nm, 'port decisions', len(port), 'naming it', len(hit))
print('runs', runs, 'port decisions', tot, 'naming the port-side ship', named)
