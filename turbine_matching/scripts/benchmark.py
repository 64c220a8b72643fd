#!/usr/bin/env python3
"""Benchmark (not a test): our pipeline against a fair PCL baseline and the naive one, per stage.

One command prints every figure of the README's speed section:
  1. offline, per scenario (`match_bag`, the same core as the nodelets, no ROS transport):
     - ours and the fair PCL baseline on the WHOLE flight, the naive baseline on the first
       --naive-scans scans only (it needs ~0.5 s per scan; labelled so);
     - thread CPU (CLOCK_THREAD_CPUTIME_ID) p50 / p95 / max of: registration per scan, each
       evaluation, each evaluation's stages (map, ground, clusters, match), and the amortized total
       per scan (registration + evaluations / scans); buffers held (map, clouds, kd-trees, grid) and
       peak RSS; first acceptance and errors; the ratio fair / ours;
  2. the stage microbenchmark (`bench_stages`: each hand-written stage against its PCL equivalent
     on identical inputs, with output agreement);
  3. as a user runs it (--launched): roscore + launch/matching.launch (use_sim_time) + `rosbag play
     --clock` of the whole flight; the nodelet manager's PROCESS CPU (utime + stime from
     /proc/<pid>/stat) over the flight divided by the scans, per thread, its peak RSS (VmHWM), and
     the matcher's per-evaluation thread CPU (diagnostics `evaluation_cpu_ms`).
CPU time, never wall time: the machine is shared. Figures still move with the load (caches,
hyper-threads): run it when the machine is quiet, twice, and compare.

  rosrun turbine_matching benchmark.py [--scenarios paper_os1_64,vlp16,clutter_mast]
      [--naive-scans 150] [--launched] [--long] [--no-stages] [--bags DIR]
      [--launched-only] [--perf-record FILE]  (perf record -g of the manager during the first
      scenario's launched flight; read it with `perf report -i FILE --no-children`)
"""
import os
import socket
import subprocess
import sys
import threading
import time
import xmlrpc.client

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
CONFIG = os.path.join(HERE, "..", "config", "matching.yaml")
sys.path.insert(0, os.path.join(HERE, "..", "test"))
import sim_bags  # noqa: E402  (the tests' bag cache)
try:
    from param_loader import cli
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(REPO, "param_loader", "src"))
    from param_loader import cli


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return dict(line.split(": ", 1) for line in out.splitlines() if ": " in line)


def make_bag(scenario, bags, hover_s=None):
    """The scenario's bag in the tests' cache (test/sim_bags.py: named with the simulator's
    fingerprint, so a bag an older simulator made is never measured)."""
    sim_bags.BAG_DIR = bags
    name = f"{scenario}_seed1" + (f"_hover{int(hover_s)}s" if hover_s else "")
    path = sim_bags.cache_path(name)
    if not os.path.exists(path):
        print(f"generating {path} ...", flush=True)
        sim_bags.drop_other_generations()
        tmp = path + ".tmp.bag"
        spec = scenario
        if hover_s:  # the same scenario, hovering in front of the rotor after the climb
            spec = sim_bags.cache_path(name, ".yaml")
            with open(spec, "w") as fh:
                fh.write(f"base: {scenario}\nname: {name}\nflight:\n  hover_s: {hover_s}\n")
        subprocess.run(["rosrun", "turbine_sim", "make_bag", "--scenario", spec, "--out", tmp, "--seed", "1"],
                       check=True, stdout=subprocess.DEVNULL)
        os.replace(tmp, path)
        os.replace(tmp[:-4] + ".truth.yaml", path[:-4] + ".truth.yaml")
    return path


def f(v, nd=1):
    try:
        return f"{float(v):.{nd}f}"
    except (TypeError, ValueError):
        return str(v)


def offline(scenario, bag, naive_scans):
    res = {}
    for p in ("ours", "fair", "naive"):
        cmd = ["rosrun", "turbine_matching", "match_bag", "--bag", bag, "--config", CONFIG, "--pipeline", p]
        if p == "naive":
            cmd += ["--max-scans", str(naive_scans)]
        res[p] = run(cmd)
    print(f"\n#### {scenario} ({res['ours']['sensor']}, {res['ours']['scans']} scans, "
          f"{res['ours']['evaluations']} evaluations; naive: first {res['naive']['scans']} scans)\n")
    print("| thread CPU ms | pipeline | p50 | p95 | max | per scan (amortized) |")
    print("|---|---|---|---|---|---|")
    rows = [("registration (per scan)", "registration"), ("evaluation (all stages)", "evaluation"),
            ("  stage map", "stage_map"), ("  stage ground", "stage_ground"),
            ("  stage clusters", "stage_cluster"), ("  stage match (ICP, checks, tracking)", "stage_match"),
            ("**total per scan**", "scan_total")]
    for label, key in rows:
        for p in ("ours", "fair", "naive"):
            r = res[p]
            name = {"ours": "**ours**", "fair": "fair PCL", "naive": "naive PCL (first scans)"}[p]
            print(f"| {label} | {name} | {f(r[f'cpu_ms_{key}_p50'])} | {f(r[f'cpu_ms_{key}_p95'])} | "
                  f"{f(r[f'cpu_ms_{key}_max'])} | {f(r[f'cpu_ms_{key}_per_scan'], 2)} |")
    print("\n| pipeline | buffers MiB (peak) | peak RSS MiB | first accepted s | horizontal m | yaw deg | wrong TF |")
    print("|---|---|---|---|---|---|---|")
    for p in ("ours", "fair", "naive"):
        r = res[p]
        acc = r.get("accepted") == "true"
        print(f"| {p} | {f(r['peak_buffers_MiB'])} | {f(r['peak_rss_MiB'])} | "
              f"{f(r['first_accept_s']) if acc else 'never'} | {f(r['horizontal_error_m'], 3) if acc else '-'} | "
              f"{f(r['yaw_error_deg'], 3) if acc else '-'} | {r['wrong_tf_evaluations']} |")
    o, b = float(res["ours"]["cpu_ms_scan_total_per_scan"]), float(res["fair"]["cpu_ms_scan_total_per_scan"])
    oe, be = float(res["ours"]["cpu_ms_evaluation_p95"]), float(res["fair"]["cpu_ms_evaluation_p95"])
    print(f"\n{scenario}: CPU per scan fair/ours = **{b / max(o, 1e-9):.1f}x** ({b:.2f} / {o:.2f} ms), "
          f"p95 evaluation fair/ours = {be / max(oe, 1e-9):.1f}x ({be:.0f} / {oe:.0f} ms)", flush=True)
    return res


# ------------------------------------------------------------------------------ launched
def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def stat_cpu_s(path):
    with open(path) as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def threads(pid):
    out = {}
    for t in os.listdir(f"/proc/{pid}/task"):
        try:
            out[int(t)] = stat_cpu_s(f"/proc/{pid}/task/{t}/stat")
        except (FileNotFoundError, ProcessLookupError):
            pass
    return out


def vmhwm_mib(pid):
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, int(-(-q * len(v) // 1)) - 1))] if v else 0.0


def launched(scenario, bag, points_topic, scans, topics=None, perf_out=None):
    """Plays `bag` (only `topics` when given) through launch/matching.launch; returns the manager's
    CPU per scan of the flight, per thread, its peak RSS, and the diagnostics' samples."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}")
    procs = []
    try:
        procs.append(subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        for _ in range(60):
            time.sleep(0.5)
            try:
                master.getSystemState("/benchmark")
                break
            except OSError:
                pass
        procs.append(subprocess.Popen(["roslaunch", os.path.join(REPO, "launch", "matching.launch"),
                                       "use_sim_time:=true", f"points:={points_topic}"],
                                      env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        pid = None
        for _ in range(120):
            time.sleep(0.5)
            code, _, uri = master.lookupNode("/benchmark", "/turbine_matching/turbine_matching_manager")
            _, _, state = master.getSystemState("/benchmark")
            ready = any(t == "/turbine_matching/clusterer/clusters_out" and any("matcher" in n or "manager" in n
                                                                                for n in ns)
                        for t, ns in state[1])
            if code == 1 and ready:
                _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/benchmark")
                break
        if pid is None:
            raise RuntimeError("the nodelet manager did not come up")
        time.sleep(2.0)  # the nodelets' start-up (model, grid) is not part of the flight
        # the matcher's evaluation CPU, from /diagnostics (a separate process: not in the manager)
        diag = subprocess.Popen([sys.executable, "-c", DIAG_LISTENER], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True)
        procs.append(diag)
        lines = []
        reader = threading.Thread(target=lambda: lines.extend(diag.stdout), daemon=True)
        reader.start()
        time.sleep(1.0)
        c0, t0 = stat_cpu_s(f"/proc/{pid}/stat"), threads(pid)
        play = ["rosbag", "play", "--clock", "-q", bag] + (["--topics"] + topics if topics else [])
        perf = None
        if perf_out:  # software clock sampling (this VM has no hardware counters)
            perf = subprocess.Popen(["perf", "record", "-e", "cpu-clock", "-F", "999", "-g", "-p", str(pid),
                                     "-o", perf_out], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        subprocess.run(play, env=env, check=True, stdout=subprocess.DEVNULL)
        if perf:
            perf.send_signal(2)
            perf.wait(60)
        time.sleep(3.0)  # the last evaluation
        c1, t1 = stat_cpu_s(f"/proc/{pid}/stat"), threads(pid)
        rss = vmhwm_mib(pid)
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
    evals, scan_ms = {}, []
    for line in lines:  # "eval <n> <ms>" (one per evaluation, deduplicated by n) or "scan <ms>"
        w = line.split()
        if len(w) == 3 and w[0] == "eval":
            evals[int(w[1])] = float(w[2])
        elif len(w) == 2 and w[0] == "scan":
            scan_ms.append(float(w[1]))
    evals = [v for k, v in evals.items() if k > 0]
    per_thread = sorted(((t1[t] - t0.get(t, 0.0)) * 1e3 / scans for t in t1), reverse=True)
    return {"cpu_ms_per_scan": (c1 - c0) * 1e3 / scans, "rss": rss, "threads": per_thread,
            "evals": evals, "scan_samples": scan_ms}


DIAG_LISTENER = r"""
import rospy
from diagnostic_msgs.msg import DiagnosticArray
def cb(m):
    for st in m.status:
        d = {kv.key: kv.value for kv in st.values}
        if "evaluation_cpu_ms" in d and "evaluations" in d:
            print("eval", d["evaluations"], d["evaluation_cpu_ms"], flush=True)
        if "last_scan_cpu_ms" in d:
            print("scan", d["last_scan_cpu_ms"], flush=True)
rospy.init_node("benchmark_diagnostics", anonymous=True)
for topic in ("/diagnostics", "/turbine_matching/diagnostics"):
    rospy.Subscriber(topic, DiagnosticArray, cb, queue_size=100)
rospy.spin()
"""


def loadavg():
    with open("/proc/loadavg") as fh:
        return " ".join(fh.read().split()[:3])


def scan_count(bag):
    """Scans (PointCloud2 messages) in the bag and its sensor, without running a pipeline."""
    import rosbag  # Debian's python3-rosbag
    with rosbag.Bag(bag) as b:
        info = b.get_type_and_topic_info().topics
    n = sum(v.message_count for v in info.values() if v.msg_type == "sensor_msgs/PointCloud2")
    sensor = "vlp16" if "/velodyne_points" in info else "os1_64"
    return {"scans": str(n), "sensor": sensor}


def rotor_buffers(bag):
    """The rotor stage's buffers (window, de-skewed scan), rotor_bag with the true pose."""
    r = run(["rosrun", "turbine_matching", "rotor_bag", "--bag", bag, "--config", CONFIG, "--pose", "true"])
    return float(r.get("peak_rotor_buffers_MiB", "nan"))


def main():
    # strict command line (param_loader.cli): a bad value or an unwritable --bags is one line, exit 2
    ap = cli.ArgumentParser(prog="benchmark.py")
    ap.add_argument("--scenarios", type=cli.names, default="paper_os1_64,vlp16,clutter_mast")
    ap.add_argument("--naive-scans", type=cli.integer(minimum=1), default=150,
                    help="scans the naive baseline processes")
    ap.add_argument("--launched", action="store_true", help="also play each bag through launch/matching.launch")
    ap.add_argument("--no-stages", action="store_true", help="skip the stage microbenchmark")
    ap.add_argument("--long", action="store_true", help="also the 10-minute memory run (ours, VLP-16 hovering)")
    ap.add_argument("--launched-only", action="store_true", help="only the launched runs (no offline, no stages)")
    ap.add_argument("--perf-record", default="", help="perf record the manager during the first launched flight")
    ap.add_argument("--bags", default=os.environ.get("TURBINE_TEST_BAGS", "/tmp/turbine_matching_test_bags"))
    a = ap.parse_args()
    cli.require_writable_dir(ap.prog, "--bags", a.bags)
    print(f"load average (1/5/15 min) at start: {loadavg()} (2 cores); all figures are CPU time", flush=True)
    scenarios = a.scenarios if isinstance(a.scenarios, list) else cli.names(a.scenarios)
    bags = {s: make_bag(s, a.bags) for s in scenarios}
    if a.launched_only:
        a.launched, a.no_stages = True, True
        results = {s: {"ours": scan_count(bags[s])} for s in scenarios}
    else:
        results = {s: offline(s, bags[s], a.naive_scans) for s in scenarios}
        rb = rotor_buffers(bags[scenarios[0]])
        r0 = results[scenarios[0]]["ours"]
        print(f"\n{scenarios[0]}: ours' buffers {float(r0['peak_buffers_MiB']):.1f} MiB (map, recent points, "
              f"clouds, model, kd-tree, grid) + the rotor stage's {rb:.1f} MiB (rotor_bag) = "
              f"**{float(r0['peak_buffers_MiB']) + rb:.1f} MiB**", flush=True)
    if not a.no_stages:
        print(f"\n#### Stages on identical inputs ({scenarios[0]}, end of the flight; bench_stages)\n", flush=True)
        out = subprocess.run(["rosrun", "turbine_matching", "bench_stages", "--bag", bags[scenarios[0]], "--config",
                              CONFIG], check=True, capture_output=True, text=True).stdout
        print(out, flush=True)
    if a.launched:
        print("\n#### As launched: launch/matching.launch + rosbag play --clock, whole flight\n")
        print("| scenario | scans | manager process CPU ms/scan | busiest threads ms/scan | peak RSS MiB | "
              "scan callback CPU ms p50 / p95 / max (1 Hz samples) | "
              "matcher evaluation CPU ms p50 / p95 / max (n) |")
        print("|---|---|---|---|---|---|---|")
        for s in scenarios:
            r = results[s]["ours"]
            topic = "/velodyne_points" if "vlp16" in r["sensor"] else "/os_cloud_node/points"
            scans = int(r["scans"])
            L = launched(s, bags[s], topic, scans,
                         perf_out=(a.perf_record or None) if s == scenarios[0] else None)
            ev = L["evals"]
            sc = L["scan_samples"]
            print(f"| {s} | {scans} | **{L['cpu_ms_per_scan']:.2f}** | "
                  f"{', '.join(f'{x:.2f}' for x in L['threads'][:4])} | {L['rss']:.0f} | "
                  f"{pct(sc, 0.5):.1f} / {pct(sc, 0.95):.1f} / {max(sc) if sc else 0:.1f} | "
                  f"{pct(ev, 0.5):.1f} / {pct(ev, 0.95):.1f} / {max(ev) if ev else 0:.1f} ({len(ev)}) |", flush=True)
        # the same flight with only /tf and /tf_static (and /clock): what the manager costs with no scan
        s = scenarios[0]
        L = launched(s, bags[s], "/unused_points", int(results[s]["ours"]["scans"]), topics=["/tf", "/tf_static"])
        print(f"\n{s} with only /tf, /tf_static and /clock played (no scan): manager "
              f"**{L['cpu_ms_per_scan']:.2f} ms per scan period** of the same flight", flush=True)
    if a.long:
        b = make_bag("vlp16", a.bags, hover_s=570)  # 30 s climb + 9.5 min hover
        r = run(["rosrun", "turbine_matching", "match_bag", "--bag", b, "--config", CONFIG])
        print(f"\n10-minute VLP-16 flight (ours): {r['scans']} scans, {r['cpu_ms_scan_total_per_scan']} ms/scan, map "
              f"{r['map_MiB_at_60s']} MiB at 1 min, {r['map_MiB_at_half']} MiB at 5 min, {r['map_MiB_at_end']} MiB "
              f"at the end; all buffers {r['peak_buffers_MiB']} MiB; peak RSS {r['peak_rss_MiB']} MiB; accepted "
              f"{r['accepted']}, error {r['horizontal_error_m']} m / {r['yaw_error_deg']} deg, "
              f"wrong TF {r['wrong_tf_evaluations']}", flush=True)
    print(f"\nload average (1/5/15 min) at the end: {loadavg()}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
