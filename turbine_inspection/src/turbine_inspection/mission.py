"""The inspection flight after lock-on, ROS-free: stations from the trajectory_gen CSV, the
simulated UAV (flies the samples exactly: a perfect tracker), clearance against the physical
turbine, and the work at every station (range-finder stream -> real firmware -> shutter pulses ->
rendered stills -> tagged images). The node only paces it, publishes and logs."""
import math
import os
from dataclasses import dataclass, replace
from typing import Any, Dict, List, Optional

import numpy as np
import turbine_description as td
from trajectory_gen.trajectory import station_rows

from . import rangefinder, seeding
from .camera import CameraModel, Renderer, RotorModel, blade_nearest, visible_sections
from .coverage import CoverageGrid
from .geometry import transform

from camera_trigger import geotag, shot_files


@dataclass
class MissionConfig:
    """The station work's parameters. No defaults here: they live once, in config/mission.yaml
    (mission_config reads every key from a param_loader.StrictLoader: mission_node from its
    private namespace, the tests through default_config: the YAML, then their own values)."""

    scenario: str                # turbine_sim scenario (name or YAML path)
    seed: int                    # range-finder noise seed base (station k uses seed + k)
    max_stations: int            # 0 = every station; N = stop after the first N (short tests)
    coverage_sections: int       # radial sections from the hub sphere to the tip
    rangefinder_rate_hz: float   # Hz, Benewake frame rate
    window_margin_m: float       # m, trigger window beyond the slab (as trigger_bridge)
    uart1_start_s: float         # s of simulated time before the first range-finder frame
    jpeg_quality: int            # 1..100, JPEG quality of the stored stills
    blur_threshold: float        # variance of the Laplacian below which a still is "blurred"
    level_tolerance_m: float     # m, tagger's on-level band around hub height
    camera: CameraModel
    # issue 15: the camera exposes shutter_lag_ms after the pulse (the board is told `LAG`); with
    # use_rotor_state the station seeds the firmware's prediction from the rotor state
    shutter_lag_ms: int          # ms, pulse -> exposure (0..2000: the firmware's LAG range)
    use_rotor_state: bool        # seed the board (SEED) from a valid, fresh rotor state
    rotor_state_max_age_s: float  # s, an older rotor state at the arrival is not used
    seed_resend_period_s: float  # s, SEED re-sent this often (>= 2 Hz: CONTRACTS 6)
    reactive_baseline: bool      # also run the reactive mode on the same stream (report figure)

    def validate(self):
        problems = []
        if not (isinstance(self.shutter_lag_ms, int) and 0 <= self.shutter_lag_ms <= 2000):
            problems.append("shutter_lag_ms must be an integer in [0, 2000], got %r"
                            % self.shutter_lag_ms)
        if not (isinstance(self.seed_resend_period_s, (int, float))
                and 0.05 <= self.seed_resend_period_s <= 0.5):
            problems.append("seed_resend_period_s must be in [0.05, 0.5] (>= 2 Hz), got %r"
                            % self.seed_resend_period_s)
        if not (isinstance(self.rotor_state_max_age_s, (int, float))
                and math.isfinite(self.rotor_state_max_age_s) and self.rotor_state_max_age_s > 0):
            problems.append("rotor_state_max_age_s must be a finite number > 0, got %r"
                            % self.rotor_state_max_age_s)
        if self.max_stations < 0:
            problems.append("max_stations must be >= 0, got %r" % self.max_stations)
        if not 1 <= self.coverage_sections <= 100:
            problems.append("coverage_sections must be in [1, 100], got %r" % self.coverage_sections)
        for name in ("rangefinder_rate_hz", "uart1_start_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append("%s must be a finite number > 0, got %r" % (name, v))
        for name in ("window_margin_m", "blur_threshold", "level_tolerance_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                problems.append("%s must be a finite number >= 0, got %r" % (name, v))
        if not 1 <= self.jpeg_quality <= 100:
            problems.append("jpeg_quality must be in [1, 100], got %r" % self.jpeg_quality)
        try:
            self.camera.validate()
        except ValueError as e:
            problems.append(str(e))
        if problems:
            raise ValueError("invalid mission parameters: " + "; ".join(problems))


def mission_config(p):
    """MissionConfig from a param_loader.StrictLoader over config/mission.yaml's keys (every key
    required and typed; validate()'s problems become the loader's). The one mapping from the
    YAML: mission_node (its private namespace) and default_config (the file) call it. None when
    a key was missing or bad (the problems are the loader's, each naming its key)."""
    cam = dict(width_px=p.int("camera/width_px", above=0),
               height_px=p.int("camera/height_px", above=0),
               hfov_deg=p.float("camera/hfov_deg", above=0.0, below=180.0))
    values = dict(
        scenario=p.str("scenario", non_empty=True), seed=p.int("seed"),
        max_stations=p.int("max_stations", minimum=0),
        coverage_sections=p.int("coverage_sections", minimum=1, maximum=100),
        rangefinder_rate_hz=p.float("rangefinder_rate_hz", above=0.0),
        window_margin_m=p.float("window_margin_m", minimum=0.0),
        uart1_start_s=p.float("uart1_start_s", above=0.0),
        jpeg_quality=p.int("jpeg_quality", minimum=1, maximum=100),
        blur_threshold=p.float("blur_threshold", minimum=0.0),
        level_tolerance_m=p.float("level_tolerance_m", minimum=0.0),
        shutter_lag_ms=p.int("camera/shutter_lag_ms", minimum=0, maximum=2000),
        use_rotor_state=p.bool("rotor_state/use"),
        rotor_state_max_age_s=p.float("rotor_state/max_age_s", above=0.0),
        seed_resend_period_s=p.float("rotor_state/seed_resend_period_s", minimum=0.05,
                                     maximum=0.5),
        reactive_baseline=p.bool("rotor_state/reactive_baseline"))
    if any(v is None for v in list(cam.values()) + list(values.values())):
        return None
    cfg = MissionConfig(camera=CameraModel(**cam), **values)
    try:
        cfg.validate()
    except ValueError as e:
        p.check(False, str(e))
        return None
    return cfg


def mission_yaml():
    """turbine_inspection's config/mission.yaml (beside the sources or the installed share/)."""
    from trajectory_gen.cli import config_file
    return config_file("turbine_inspection", __file__, "config", "mission.yaml")


def default_config(**overrides):
    """config/mission.yaml's MissionConfig (the values mission_node starts with), then
    `overrides` (MissionConfig fields; camera=CameraModel(...)), validated. A key the YAML lacks
    or holds badly raises param_loader.ParamError naming it. The YAML's other keys are
    mission_node's own (output_dir, the timeouts, the node names ...), not read here."""
    import yaml
    from param_loader import StrictLoader
    path = mission_yaml()
    with open(path) as f:
        tree = yaml.safe_load(f) or {}
    p = StrictLoader(tree, "turbine_inspection.mission.default_config", path + ": ")
    cfg = mission_config(p)
    for k in p.unknown_keys():  # mission_node's keys
        p.ignore(k)
    p.finish()
    cfg = replace(cfg, **overrides)
    cfg.validate()
    return cfg


# ------------------------------------------------------------------------------ trajectory
def extract_stations(cols):
    """Stations in flight order from trajectory_gen CSV columns (csv_io.read_csv)."""
    out = []
    for k, j in station_rows(cols["station_id"]):
        out.append({"id": int(cols["station_id"][k]), "row_first": k, "row_last": j,
                    "side": str(cols["side"][k]), "level": str(cols["level"][k]),
                    "radial_m": float(cols["radial_m"][k]), "dwell_s": float(cols["dwell_s"][k]),
                    "t_start_s": float(cols["time_from_start"][k]),
                    "t_end_s": float(cols["time_from_start"][j]),
                    "position": [float(cols[c][k]) for c in ("t_x", "t_y", "t_z")],
                    "q_xyzw": [float(cols[c][k]) for c in ("q_x", "q_y", "q_z", "q_w")],
                    "gimbal_pitch_rad": float(cols["gimbal_pitch"][k])})
    return out


def truncate(cols, stations, max_stations):
    """Keep the flight up to the end of the first max_stations stations (0 = all)."""
    if max_stations <= 0 or max_stations >= len(stations):
        return cols, stations
    last = stations[max_stations - 1]["row_last"]
    return {c: v[:last + 1] for c, v in cols.items()}, stations[:max_stations]


def positions(cols):
    return np.stack([np.asarray(cols[c], float) for c in ("t_x", "t_y", "t_z")], axis=1)


def path_length_m(points):
    p = np.asarray(points, float)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def clearance(points_world, T_world_turbine, turbine_params, step_m=0.1):
    """Minimum clearance (m) of the flown polyline (densified to <= step_m) from each part of the
    turbine placed at T_world_turbine (trajectory_gen's signed distances), and the lowest height
    above the tower foot."""
    from trajectory_gen.geometry import TurbineGeometry
    from trajectory_gen.safety import densify
    p = np.asarray(points_world, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0 or not np.isfinite(p).all():
        raise ValueError("flown points must be a finite (N>=1, 3) array")
    T = np.asarray(T_world_turbine, float)
    pt = (p - T[:3, 3]) @ T[:3, :3]
    if len(pt) > 1:
        pt, _ = densify(pt, np.arange(len(pt), dtype=float), step_m)
    clear = TurbineGeometry(turbine_params).clearances(pt)
    out = {k: float(np.min(v)) for k, v in clear.items()}
    out["ground_height"] = float(pt[:, 2].min())
    return out


# ------------------------------------------------------------------------------ stations
HOST_REACTION_S = 0.02  # s, a host's reaction to a board line (the bridge reads it, answers)

@dataclass
class World:
    """What the mission knows and what is physically true.
    T_world_turbine_match: the accepted TF (what the UAV side believes: tagger geometry).
    T_world_turbine_phys: where the turbine really is in the world (odometry) frame the UAV flies
    in, i.e. the simulator's apparent pose (true pose when there is no odometry error)."""
    T_world_turbine_match: np.ndarray
    T_world_turbine_phys: np.ndarray
    rotor: RotorModel
    rotor_width_m: float
    rpm: float
    blade_angle_at_start_deg: float
    # mission time 0 - the simulator's time 0 (s): the demo's rotor is the one the live LiDAR
    # simulator scans (turbine_sim's ~start_time_out), so the rotor state applies to it
    rotor_time_offset_s: float = 0.0

    def rotor_angle_deg(self, t_s):
        return self.blade_angle_at_start_deg + 6.0 * self.rpm * (t_s + self.rotor_time_offset_s)


@dataclass
class Tools:
    make_rangefinder_stream: str
    fw_sim: str
    elf: str
    fw_host: str = ""
    backend: str = "auto"  # auto | simavr | host (rangefinder.firmware_command)


class StationRunner:
    """Does one station's work: stream, firmware, stills, sidecars, coverage."""

    def __init__(self, cfg: MissionConfig, world: World, tools: Tools, out_dir: str, tagging,
                 stamp_base_s=0.0, log=None, georef=None, camera_info=None, run_id=None):
        """georef (camera_trigger.geotag.Georeference of world) and camera_info (CameraInfo):
        the geotags of the stills; run_id: in every file name (never-overwrite, CONTRACTS 8.4)."""
        from camera_trigger import geotag, store
        cfg.validate()
        self.georef = georef
        self.camera_info = camera_info or geotag.CameraInfo.from_hfov(
            "turbine_inspection", "simulated gimbal camera", cfg.camera.hfov_deg,
            cfg.camera.width_px, cfg.camera.height_px, 13.2)
        self.ledger = store.StoreLedger()
        self.cfg, self.world, self.tools, self.tagging = cfg, world, tools, tagging
        self.out_dir = out_dir
        self.img_dir = os.path.join(out_dir, "images")
        self.work_dir = os.path.join(out_dir, "work")
        os.makedirs(self.img_dir, exist_ok=True)
        os.makedirs(self.work_dir, exist_ok=True)
        self.run_id = run_id or store.unique_run_id(self.img_dir, "shot_")
        r = world.rotor
        self.turbine = tagging.Turbine(hub_height=r.hub_height, rotor_radius=r.rotor_radius,
                                       rotor_width=world.rotor_width_m,
                                       rotor_overhang=r.rotor_overhang,
                                       rotor_tilt_deg=r.rotor_tilt_deg, hub_diameter=r.hub_diameter)
        err = td.validate(self.turbine)
        if err:
            raise ValueError("turbine: " + err)
        self.renderer = Renderer(cfg.camera, r, world.T_world_turbine_phys)
        self.grid = CoverageGrid.uniform(r.blades, r.hub_diameter / 2.0, r.rotor_radius,
                                         cfg.coverage_sections)
        self.stamp_base = stamp_base_s
        self.log = log or (lambda msg: None)
        self.indexer = tagging.BladeIndexer(blades=r.blades, rpm=world.rpm)

    def run(self, k, st, t_mission_start_s, on_pulses=None, session=None, rotor_estimate=None):
        """Station k (flight order) with its dict from extract_stations; t_mission_start_s: the
        mission time of arrival (rotor phase). on_pulses([(seq, t_mission_s, distance_m, mode)])
        is called as soon as the firmware has fired, before the stills are rendered (a simulated
        trigger releases its shots then). session: the board session (boot_count) of this dwell
        when a station may be dwelt at more than once (default: k + 1). rotor_estimate
        (seeding.RotorEstimate, mission time): the newest rotor state at the arrival; with
        cfg.use_rotor_state, a valid fresh one seeds the board's prediction (SEED), otherwise the
        board is reactive."""
        import time
        t0 = time.monotonic()
        cfg = self.cfg
        T_wb = transform(st["position"], st["q_xyzw"])
        geo = rangefinder.station_geometry(self.turbine, self.world.T_world_turbine_phys, T_wb,
                                           st["gimbal_pitch_rad"], self.tagging)
        res = {"index": k, "id": st["id"], "side": st["side"], "level": st["level"],
               "radial_m_planned": round(st["radial_m"], 3), "dwell_s": round(st["dwell_s"], 3),
               "t_arrival_s": round(st["t_start_s"], 3), "gimbal_pitch_deg":
               round(math.degrees(st["gimbal_pitch_rad"]), 2), "shots": 0, "images": []}
        if not geo.hits:
            res["error"] = "gimbal ray misses the disc: " + geo.reason
            return res
        res.update({"radial_m": round(geo.radial_m, 3), "distance_m": round(geo.distance_m, 3),
                    "aim_angle_deg": round(geo.aim_angle_deg, 2)})
        wd = os.path.join(self.work_dir, "station_%02d" % k if session is None else
                          "station_%02d_b%03d" % (k, session))
        os.makedirs(wd, exist_ok=True)
        rf_bin, stream, present = self._range_finder_stream(k, st, geo, t_mission_start_s, wd)
        passes = int(np.count_nonzero(np.diff(present.astype(int)) == 1) + int(present[0]))
        win = rangefinder.trigger_window_cm(geo.distance_m, geo.cos_incidence,
                                            self.world.rotor_width_m, cfg.window_margin_m)
        seed = self.seed_plan(T_wb, st, t_mission_start_s, rotor_estimate)
        fw = self._run_board(st, rf_bin, win, wd, seed)
        t_fw = time.monotonic()
        if on_pulses is not None:
            on_pulses([(p.seq, t_mission_start_s + p.t_sim_s - cfg.uart1_start_s,
                        p.distance_cm / 100.0, p.mode) for p in fw.pulses])
        res.update({"window_cm": list(win), "blade_passes_in_stream": passes,
                    "firmware_backend": fw.backend,
                    "frames": int(len(present)), "firmware_status": fw.status,
                    "firmware_errors": fw.errors})
        boot = session or k + 1  # every dwell is a fresh board session in simavr
        for p in fw.pulses:
            self._shoot(p, boot, st, T_wb, geo, t_mission_start_s, res)
        res["shots"] = len(fw.pulses)  # fired; images stored: len(res["images"])
        res["prediction"] = self.prediction_figures(st, T_wb, geo, t_mission_start_s, stream,
                                                    win, fw, seed, rf_bin, wd)
        res["wall_s"] = {"stream_and_firmware": round(t_fw - t0, 3),
                         "render_and_tag": round(time.monotonic() - t_fw, 3)}
        return res

    def _range_finder_stream(self, k, st, geo, t_mission_start_s, wd):
        """The simulator's range-finder stream of the dwell (rotor phase at the arrival, noise
        seed cfg.seed + k) into wd: (binary file for the board, the stream's columns, the
        frames with a blade in the beam)."""
        w = self.world
        sc = os.path.join(wd, "scenario.yaml")
        rangefinder.write_scenario_overlay(sc, self.cfg.scenario,
                                           w.rotor_angle_deg(t_mission_start_s))
        rf_bin, rf_csv = os.path.join(wd, "rf.bin"), os.path.join(wd, "rf.csv")
        rangefinder.make_stream(self.tools.make_rangefinder_stream, sc, geo, w.rpm, st["dwell_s"],
                                rf_bin, rf_csv, self.cfg.seed + k, self.cfg.rangefinder_rate_hz)
        stream = rangefinder.read_stream_csv(rf_csv)
        return rf_bin, stream, np.asarray(stream["blade_present"]) > 0.5

    def _run_board(self, st, rf_bin, win, wd, seed):
        """The trigger firmware on the stream with the host's lines (seed["lines"]); when the
        board drops a seed, the run again as the host would have reacted (seed updated)."""
        cfg, tools = self.cfg, self.tools
        fw = rangefinder.run_firmware(tools.fw_sim, tools.elf, rf_bin, win, st["dwell_s"], wd,
                                      cfg.uart1_start_s, cfg.rangefinder_rate_hz, tools.fw_host,
                                      tools.backend, extra_host_lines=seed["lines"])
        drops = [t for t, line in fw.lines if line.startswith("SEED dropped")]
        if not (seed["used"] and drops):
            return fw
        # The host stops seeding when the board drops the seed (CONTRACTS 6): `SEED OFF` and
        # `MODE R` HOST_REACTION_S after the drop line, no SEED after it. The file-fed board
        # cannot hear that during the run, so it runs again with those lines: it is
        # deterministic, so everything before the drop is the same run.
        t_drop = drops[0] / 1e6
        seed["lines"] = [(t, line) for t, line in seed["lines"]
                         if not (line.startswith("SEED") and t > t_drop)]
        seed["lines"] += [(t_drop + HOST_REACTION_S, "SEED OFF"),
                          (t_drop + HOST_REACTION_S + 0.01, "MODE R")]
        seed["stopped_after_drop_at_s"] = t_drop - cfg.uart1_start_s
        seed["first_run_drops"] = [line for _, line in fw.lines
                                   if line.startswith("SEED dropped")]
        return rangefinder.run_firmware(tools.fw_sim, tools.elf, rf_bin, win, st["dwell_s"], wd,
                                        cfg.uart1_start_s, cfg.rangefinder_rate_hz, tools.fw_host,
                                        tools.backend, extra_host_lines=seed["lines"],
                                        tag="_after_drop")

    def _shoot(self, p, boot, st, T_wb, geo, t_mission_start_s, res):
        """One pulse of the board: the still the camera exposes shutter_lag_ms later (rendered,
        its sections on the coverage grid), tagged and stored; listed in res["images"], or in
        res["images_not_stored"] when it could not be stored."""
        cfg, w = self.cfg, self.world
        t_m = t_mission_start_s + p.t_sim_s - cfg.uart1_start_s
        lag_s = cfg.shutter_lag_ms / 1000.0
        t_exp = t_m + lag_s  # the camera exposes shutter_lag_ms after the pulse
        rotor = w.rotor_angle_deg(t_exp)
        img = self.renderer.render(st["position"], T_wb[:3, :3], st["gimbal_pitch_rad"], rotor)
        sharp = self.tagging.laplacian_variance(img)
        vis = visible_sections(cfg.camera, w.rotor, w.T_world_turbine_phys, st["position"],
                               T_wb[:3, :3], st["gimbal_pitch_rad"], rotor,
                               self.grid.section_edges_m)
        face = "front" if geo.front_side else "back"
        self.grid.add(face, st["level"], vis)
        blade, off = blade_nearest(w.rotor, rotor, geo.aim_angle_deg)
        in_image = seeding.blade_offset_in_image(cfg.camera, w.rotor, w.T_world_turbine_phys,
                                                 st["position"], T_wb[:3, :3],
                                                 st["gimbal_pitch_rad"], rotor, blade, w.rpm)
        stamp = self.stamp_base + t_m
        shot = {"seq": p.seq, "boot_count": boot, "stamp": round(stamp, 6),
                "board_time_us": p.board_time_us, "distance_m": p.distance_cm / 100.0,
                "mode": p.mode, "stamp_uncertainty_s": 0.0}
        base = shot_files.base_name(self.run_id, boot, p.seq)
        sidecar = self._sidecar(shot, stamp, base, lag_s, sharp, st, T_wb)
        sidecar["sim_truth"] = {"mission_time_s": round(t_m, 4),
                                "exposure_mission_time_s": round(t_exp, 4),
                                "rotor_angle_deg": round(rotor % 360.0, 2),
                                "blade_in_beam": blade,
                                "blade_offset_from_aim_deg": round(off, 2),
                                "blade_offset_from_aim_at_pulse_deg": round(blade_nearest(
                                    w.rotor, w.rotor_angle_deg(t_m), geo.aim_angle_deg)[1], 2),
                                "blade_offset_in_image": in_image,
                                "sections_visible": {str(b): s for b, s in vis.items()}}
        sidecar = self._store(base, img, sidecar, st, T_wb)
        if sidecar["image"] is None:
            res.setdefault("images_not_stored", []).append(
                {"base": base, "seq": p.seq, "boot_count": boot, "stamp": shot["stamp"],
                 "error": sidecar.get("image_not_stored")})
            return
        res["images"].append({"file": "images/" + sidecar["image"], "seq": p.seq,
                              "t_mission_s": round(t_m, 3), "blade": blade, "mode": p.mode,
                              "blade_offset_deg": round(off, 2),
                              "blade_offset_in_image": in_image,
                              "sharpness": round(sharp, 1),
                              "distance_m": p.distance_cm / 100.0})

    def _sidecar(self, shot, stamp, base, lag_s, sharp, st, T_wb):
        """The tagger's sidecar of one shot (stamp: its pulse, s; the image lag_s later): where
        the gimbal ray meets the matched disc, the station, the blade index."""
        w = self.world
        o, d = self.tagging.gimbal_ray(T_wb, [0, 0, 0], 0.0, st["gimbal_pitch_rad"])
        hit = self.tagging.intersect_disc(self.turbine, w.T_world_turbine_match, o, d)
        station = {"station_id": st["id"], "side": st["side"], "level": st["level"],
                   "radial_m": st["radial_m"]}
        return self.tagging.make_sidecar(
            shot=shot, image_file=base + ".jpg", image_stamp_s=stamp + lag_s, sharpness=sharp,
            blur_threshold=self.cfg.blur_threshold, T_world_base=T_wb,
            T_world_turbine=w.T_world_turbine_match, turbine=self.turbine, hit=hit,
            level_tolerance_m=self.cfg.level_tolerance_m,
            blade_index=self.indexer.index(st["id"], stamp), station=station)

    def _store(self, base, img, sidecar, st, T_wb):
        """The still and its sidecar (geotagged when the world is georeferenced) into the
        images folder, never overwriting one; a file that could not be stored is logged.
        Returns the stored sidecar (its "image" None when the still was not stored)."""
        geo_tag = None
        if self.georef is not None:
            T_tb = np.linalg.inv(self.world.T_world_turbine_match) @ T_wb
            geo_tag = geotag.geo_block(georef=self.georef, p_camera_world=T_wb[:3, 3],
                                       R_world_base=T_wb[:3, :3], gimbal_yaw_rad=0.0,
                                       gimbal_pitch_rad=st["gimbal_pitch_rad"],
                                       relative_altitude_m=float(T_tb[2, 3]),
                                       relative_altitude_basis="turbine ground")
        n_failed = len(self.ledger.not_stored)
        sidecar = shot_files.save_shot(folder=self.img_dir, base=base, image=img,
                                       jpeg_quality=self.cfg.jpeg_quality, sidecar=sidecar,
                                       geo=geo_tag, camera=self.camera_info, run_id=self.run_id,
                                       ledger=self.ledger)
        for e in self.ledger.not_stored[n_failed:]:
            self.log("NOT STORED %s: %s" % (e["file"], e["error"]))
        return sidecar

    # -------------------------------------------------------------- issue 15: seeded prediction
    def seed_plan(self, T_wb, st, t_arrival_s, est):
        """The host lines that set the board up for this dwell (simulated time, the board's
        power-on at 0; the stream starts at uart1_start_s = the arrival): `LAG`, then `MODE P` and
        a `SEED` every seed_resend_period_s from the arrival on when the rotor state may seed the
        board, else `MODE R` (the reactive mode: the old behaviour). The aim point is the host's
        own (the matched turbine frame and the UAV's pose), as the bridge would compute it."""
        cfg = self.cfg
        u0 = cfg.uart1_start_s
        lines = [(u0 - 0.25, "LAG %d" % cfg.shutter_lag_ms)]
        out = {"lines": lines, "used": False, "estimate": None}
        why = ("rotor state switched off (use_rotor_state false)" if not cfg.use_rotor_state
               else seeding.seed_refusal(est, t_arrival_s, cfg.rotor_state_max_age_s))
        geo = None
        if not why:
            geo = rangefinder.station_geometry(self.turbine, self.world.T_world_turbine_match,
                                               T_wb, st["gimbal_pitch_rad"], self.tagging)
            if not geo.hits:
                why = "the gimbal ray misses the matched disc: " + geo.reason
        if est is not None:
            out["estimate"] = {"age_s_at_arrival": round(t_arrival_s - est.stamp_s, 3),
                               "valid": bool(est.valid),
                               "rpm": round(abs(est.angular_velocity_rad_s) * 30.0 / math.pi, 4),
                               "angular_velocity_rad_s": round(est.angular_velocity_rad_s, 6),
                               "blade_azimuth_deg": round(math.degrees(est.blade_azimuth_rad), 3),
                               "blade_observations": int(est.blade_observations)}
        if why:
            lines.append((u0 - 0.22, "MODE R"))
            out["reason"] = why
            return out
        clock = seeding.BoardClock(t_arrival_s - u0)
        aim = seeding.aim_azimuth_rad(geo.aim_angle_deg)
        seeds = seeding.seed_lines(est, aim, clock, t_arrival_s, t_arrival_s + st["dwell_s"],
                                   cfg.seed_resend_period_s)
        lines.append((u0 - 0.22, "MODE P"))
        lines += [(t - t_arrival_s + u0, line) for t, line in seeds]
        out.update({"used": bool(seeds), "reason": "" if seeds else "no seed (rotor stopped)",
                    "aim_azimuth_rad": aim, "clock": clock, "seeds_sent": len(seeds),
                    "period_s": seeding.pass_period_s(est), "est": est})
        return out

    def prediction_figures(self, st, T_wb, geo, t_arrival_s, stream, win, fw, seed, rf_bin, wd):
        """The station's issue-15 figures (report.json `stations[].prediction`): the seed, the
        predicted vs observed pass times, the first-shot delay after the arrival, the shots
        fired predictively, the blade's offset from the image centre at every exposure, and the
        same for the reactive mode on the same stream (a second firmware run, MODE R, no seed:
        its shots are not stored as images, their offsets come from the same projection)."""
        cfg, w = self.cfg, self.world
        u0, lag_s = cfg.uart1_start_s, cfg.shutter_lag_ms / 1000.0
        period_true = 60.0 / (w.rotor.blades * abs(w.rpm)) if w.rpm else float("inf")
        out = {"seeded": bool(seed["used"]), "seed_not_used_because": seed.get("reason", ""),
               "rotor_state": seed["estimate"], "shutter_lag_ms": cfg.shutter_lag_ms,
               "blade_period_s": round(period_true, 4) if math.isfinite(period_true) else None}
        if seed["used"]:
            out["seeds_sent"] = sum(1 for _, line in seed["lines"]
                                    if line.startswith("SEED ") and line != "SEED OFF")
            out["seed_period_s"] = round(seed["period_s"], 5)
            out["seeds_dropped_by_board"] = seed.get("first_run_drops") or [
                line for _, line in fw.lines if line.startswith("SEED dropped")]
            if "stopped_after_drop_at_s" in seed:  # the host stopped seeding then (reactive)
                out["seeding_stopped_after_drop_at_s"] = round(seed["stopped_after_drop_at_s"], 4)
            out["board_errors"] = list(fw.errors)  # e.g. a SEED refused (ERR ...)
            pongs = [int(line.split()[1]) for _, line in fw.lines
                     if line.startswith("PONG ") and line.split()[1].isdigit()]
            chk = seed["clock"].check_pongs(fw.pings_s, pongs)
            out["clock_check_max_pong_error_us"] = chk
            # predicted (the seed's estimate, the host's aim) vs observed (the range finder's
            # passages: centre of the returns in the window) vs true (the blade centre line)
            t0, t1 = t_arrival_s, t_arrival_s + st["dwell_s"]
            pred = [t - t_arrival_s for t in seeding.crossings_s(seed["est"],
                                                                 seed["aim_azimuth_rad"],
                                                                 t0 - 1.0, t1 + 1.0)]
            truth_est = seeding.RotorEstimate(
                t0, True, -w.rpm * 2.0 * math.pi / 60.0,
                -math.radians(w.rotor_angle_deg(t0)) % seeding.BLADE_PITCH_RAD)
            true = [t - t_arrival_s for t in seeding.crossings_s(
                truth_est, seeding.aim_azimuth_rad(geo.aim_angle_deg), t0 - 1.0, t1 + 1.0)]
            obs = seeding.observed_passes_s(stream["t_s"], stream["distance_m"], win)
            pairs = seeding.pair_passes(pred, obs, seed["period_s"])
            out["passes"] = pairs
            errs = [abs(p["error_ms"]) for p in pairs]
            out["pass_error_ms"] = {"mean_abs": round(float(np.mean(errs)), 1) if errs else None,
                                    "max_abs": round(float(np.max(errs)), 1) if errs else None,
                                    "observed": len(obs), "paired": len(pairs)}
            # the estimate's own error: each prediction against the nearest true crossing
            vs_true = [1e3 * (p - true[int(np.argmin(np.abs(np.asarray(true) - p)))])
                       for p in pred] if true else []
            out["predicted_minus_true_ms"] = {
                "mean": round(float(np.mean(vs_true)), 1) if vs_true else None,
                "max_abs": round(float(np.max(np.abs(vs_true))), 1) if vs_true else None}

        def figures(pulses):
            offs = []
            for p in pulses:
                rotor = w.rotor_angle_deg(t_arrival_s + p.t_sim_s - u0 + lag_s)
                blade, _ = blade_nearest(w.rotor, rotor, geo.aim_angle_deg)
                offs.append(seeding.blade_offset_in_image(
                    cfg.camera, w.rotor, w.T_world_turbine_phys, st["position"], T_wb[:3, :3],
                    st["gimbal_pitch_rad"], rotor, blade, w.rpm))
            k, n = seeding.middle_half(offs)
            first = (pulses[0].t_sim_s - u0) if pulses else None
            return {"shots": n, "in_middle_half": k,
                    "predictive_shots": sum(1 for p in pulses if p.mode == "P"),
                    "first_shot_delay_s": None if first is None else round(first, 4),
                    "first_shot_within_period": bool(first is not None and first <= period_true),
                    "offset_fraction_abs_max": round(max(abs(o["fraction"]) for o in offs
                                                         if o is not None), 4)
                    if any(o is not None for o in offs) else None}

        out["shots"] = figures(fw.pulses)
        if seed["used"] and cfg.reactive_baseline:
            lines = [(u0 - 0.25, "LAG %d" % cfg.shutter_lag_ms), (u0 - 0.22, "MODE R")]
            base = rangefinder.run_firmware(self.tools.fw_sim, self.tools.elf, rf_bin, win,
                                            st["dwell_s"], wd, u0, cfg.rangefinder_rate_hz,
                                            self.tools.fw_host, self.tools.backend,
                                            extra_host_lines=lines, tag="_reactive")
            out["reactive_baseline"] = figures(base.pulses)
        elif not seed["used"]:
            out["reactive_baseline"] = dict(out["shots"], note="the shots themselves (reactive)")
        return out
