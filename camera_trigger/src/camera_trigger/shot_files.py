"""One shot on disk: `shot_<run id>_b<boot>_s<seq>.jpg` (geotagged, geotag.py) + the `.yaml`
sidecar with the same base name (the machine-readable truth), both written never-overwrite
(store.py). Used by the image tagger and by the simulated mission, so both write the same files."""
import os
from typing import Any, Dict, Optional

import numpy as np
import yaml

from . import geotag, store


def base_name(run_id: str, boot_count: int, seq: int) -> str:
    return "shot_%s_b%03d_s%06d" % (run_id, boot_count, seq)


def labels_of(sidecar: Dict[str, Any], run_id: str) -> Dict[str, Any]:
    """Our XMP namespace, from the sidecar (None values are not written)."""
    shot = sidecar["shot"]
    return {"RunId": run_id, "BootCount": shot["boot_count"], "ShotSeq": shot["seq"],
            "Blade": sidecar.get("blade_index"), "Face": sidecar.get("side"),
            "Level": sidecar.get("level"), "RadialPositionM": sidecar.get("radial_m"),
            "StationId": sidecar.get("station_id"), "Sharpness": sidecar.get("sharpness"),
            "Blurred": None if sidecar.get("blurred") is None else str(sidecar["blurred"]).lower()}


def save_shot(*, folder: str, base: str, image: Optional[np.ndarray], jpeg_quality: int,
              sidecar: Dict[str, Any], geo: Optional[Dict[str, Any]],
              camera: geotag.CameraInfo, run_id: str, ledger: store.StoreLedger
              ) -> Dict[str, Any]:
    """Writes base.jpg (if image is not None) and base.yaml into folder; returns the sidecar as
    written. An image that cannot be stored (full disk, unwritable folder, name taken) leaves
    `image: null` and `image_not_stored: <errno: text>` in the sidecar and an entry in the ledger;
    the sidecar is still attempted (it is small). Raises nothing for storage errors."""
    sidecar = dict(sidecar)
    sidecar["run_id"] = run_id
    sidecar["geo"] = geo
    sidecar["camera"] = {"make": camera.make, "model": camera.model,
                         "focal_length_mm": round(camera.focal_length_mm, 4),
                         "sensor_width_mm": camera.sensor_width_mm,
                         "sensor_height_mm": round(camera.sensor_height_mm, 4),
                         "focal_length_35mm": camera.focal_35mm()}
    shot = sidecar["shot"]
    info = {"seq": shot["seq"], "boot_count": shot["boot_count"], "stamp": shot["stamp"]}
    sidecar["image"] = None
    if image is not None:
        name = base + ".jpg"
        if geo is None:
            tags = {}
            sidecar["geotag"] = "none: no pose at the shot's stamp"
        else:
            tags = geotag.build_tags(geo=geo, camera=camera, width_px=int(image.shape[1]),
                                     height_px=int(image.shape[0]), stamp_s=shot["stamp"],
                                     labels=labels_of(sidecar, run_id))
        ok = ledger.write(os.path.join(folder, name), geotag.encode_jpeg(image, jpeg_quality),
                          what="image", fill=(lambda p: geotag.apply_tags(p, tags)) if tags
                          else None, **info)
        if ok:
            sidecar["image"] = name
        else:
            sidecar["image_not_stored"] = ledger.not_stored[-1]["error"]
    text = yaml.safe_dump(sidecar, sort_keys=False)
    ledger.write(os.path.join(folder, base + ".yaml"), text.encode(), what="sidecar", **info)
    return sidecar
