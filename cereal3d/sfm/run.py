"""Structure from motion with pycolmap (CPU): SIFT, matching on chosen image pairs, incremental mapping.

Matching every pair of ~300 images costs ~45,000 pair matches, so by default pairs come from the
capture itself: each phone image is matched with the next few in capture (name) order, and with
the few images most similar to it by a global descriptor built from the capture's own SIFT
features (VLAD on a vocabulary clustered from those features), which closes loops when the phone
comes back to a viewpoint. The depth camera's colour frame is a single image with another lens,
so it is matched with every phone image (or with its most similar ones). Exhaustive matching stays
available (`sfm.pairing: exhaustive`). The depth colour camera takes its factory intrinsics from
calibration.json, and the phone those of the sample's own calibration.json where the sheet gives
one (else its EXIF focal length as a start); each is held fixed or used as a prior by config.
"""

from __future__ import annotations

import os
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pycolmap

from cereal3d.errors import InputError
from cereal3d.ingest.calibration import colmap_camera

PHONE, DEPTH = "phone", "depth"
CALIBRATED_PHONE = "phone_calibrated"  # camera_ids key of phone cameras from a calibration.json


@dataclass(frozen=True)
class SfmParams:
    """Config section `sfm`."""

    pairing: str  # sequential_loop | exhaustive
    sequential_overlap: int
    retrieval_neighbors: int
    retrieval_words: int
    retrieval_descriptors_per_image: int
    depth_pairs: int  # 0 = every phone image
    max_image_size_px: int
    max_num_features: int
    phone_camera_model: str
    depth_camera_intrinsics: str  # fixed | prior
    phone_intrinsics: str  # fixed | prior: a sample's phone calibration.json, where given
    min_registered_fraction: float
    seed: int
    deterministic_mapping: bool  # map (bundle-adjust) on one thread: same model for any `threads`
    final_ba_cauchy_scale_px: float  # 0 = no final robust bundle adjustment

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> SfmParams:
        return cls(**cfg)


@dataclass(frozen=True)
class SfmResult:
    """The largest model and what was done to get it."""

    reconstruction: pycolmap.Reconstruction
    summary: dict[str, Any]


def run_sfm(
    sample: str,
    image_dir: Path,
    manifest: dict[str, Any],
    work_dir: Path,
    params: SfmParams,
    threads: int,
) -> SfmResult:
    """Extract, pair, match and map one capture; return the largest model and its summary."""
    work_dir.mkdir(parents=True, exist_ok=True)
    database = work_dir / "database.db"
    if database.exists():
        database.unlink()
    start = time.perf_counter()
    camera_ids = extract_features(database, image_dir, manifest, params, threads)
    extraction_s = time.perf_counter() - start
    return match_and_map(
        sample,
        database,
        image_dir,
        manifest,
        work_dir,
        camera_ids,
        params,
        threads,
        {"extraction_s": extraction_s},
    )


def match_and_map(
    sample: str,
    database: Path,
    image_dir: Path,
    manifest: dict[str, Any],
    work_dir: Path,
    camera_ids: dict[str, list[int]],
    params: SfmParams,
    threads: int,
    timings: dict[str, float],
) -> SfmResult:
    """Pair, match and map a database that holds the features; `timings` gains the step times."""
    pycolmap.set_random_seed(params.seed)
    timings = dict(timings)
    start = time.perf_counter()
    pairs = choose_pairs(database, params) if params.pairing != "exhaustive" else None
    timings["pairing_s"] = time.perf_counter() - start
    start = time.perf_counter()
    match_pairs(database, pairs, work_dir, params, threads)
    timings["matching_s"] = time.perf_counter() - start
    start = time.perf_counter()
    reconstruction = map_largest_model(database, image_dir, work_dir, camera_ids, params, threads)
    timings["mapping_s"] = time.perf_counter() - start
    start = time.perf_counter()
    refine_robustly(reconstruction, camera_ids, params, threads)
    timings["refinement_s"] = time.perf_counter() - start
    with pycolmap.Database.open(database) as db:
        n_pairs = len(pairs) if pairs is not None else _n_exhaustive(db.num_images())
        n_verified = sum(n > 0 for n in db.read_two_view_geometry_num_inliers()[1])
    summary = summarise(sample, reconstruction, manifest, n_pairs, n_verified, timings, params)
    return SfmResult(reconstruction, summary)


# ---------------------------------------------------------------------------- features


def extract_features(
    database: Path, image_dir: Path, manifest: dict[str, Any], params: SfmParams, threads: int
) -> dict[str, list[int]]:
    """SIFT for every staged image, one camera per group and image size; returns group -> camera ids.

    Phone images share a camera per (size, EXIF focal) with the EXIF focal length as a prior, or,
    with a phone calibration, one per EXIF orientation with the calibrated intrinsics turned to
    match; the depth colour frames share one PINHOLE camera with the calibration.json intrinsics.
    """
    extraction = pycolmap.FeatureExtractionOptions(
        max_image_size=params.max_image_size_px, num_threads=threads, use_gpu=False
    )
    extraction.sift.max_num_features = params.max_num_features
    camera_ids: dict[str, list[int]] = defaultdict(list)
    with pycolmap.Database.open(database):  # creates it: import_images needs an existing file
        pass
    for group, names, reader in _camera_batches(manifest, params):
        # Import first (one thread, in name order) so that image ids do not depend on which
        # extraction thread finishes first; the extractor then fills in the existing images.
        pycolmap.import_images(
            database,
            image_dir,
            camera_mode=pycolmap.CameraMode.SINGLE,
            image_names=names,
            options=reader,
        )
        pycolmap.extract_features(
            database,
            image_dir,
            image_names=names,
            camera_mode=pycolmap.CameraMode.SINGLE,
            reader_options=reader,
            extraction_options=extraction,
            device=pycolmap.Device.cpu,
        )
        with pycolmap.Database.open(database) as db:
            camera_id = db.read_image_with_name(names[0]).camera_id
        camera_ids[group].append(camera_id)
        if group == PHONE and manifest.get("phone_calibration") is not None:
            camera_ids[CALIBRATED_PHONE].append(camera_id)
    return dict(camera_ids)


def _camera_batches(
    manifest: dict[str, Any], params: SfmParams
) -> list[tuple[str, list[str], pycolmap.ImageReaderOptions]]:
    """Images grouped by the camera they share, each with the reader options that create it."""
    phone_calibration = manifest.get("phone_calibration")
    batches: dict[tuple, list[str]] = defaultdict(list)
    for image in manifest["images"]:
        focal = image.get("focal_px") if image["group"] == PHONE else None
        if image["group"] == PHONE and phone_calibration is not None:
            focal = None  # the calibration, not EXIF, gives the focal length
        orientation = image.get("exif_orientation", 1) if phone_calibration is not None else 1
        key = (
            image["group"], image["width"], image["height"],
            round(focal, 1) if focal else None, orientation,
        )
        batches[key].append(image["name"])
    result = []
    for key, names in sorted(batches.items(), key=lambda kv: str(kv[0])):
        group, width, height, focal, orientation = key
        reader = pycolmap.ImageReaderOptions(camera_model=params.phone_camera_model)
        calibration = manifest.get("calibration")
        if group == PHONE and phone_calibration is not None:
            model, values = colmap_camera(phone_calibration, orientation)
            reader.camera_model = model
            reader.camera_params = ",".join(str(v) for v in values)
        elif group == DEPTH and calibration is not None:
            reader.camera_model = "PINHOLE"
            reader.camera_params = ",".join(
                str(float(calibration[k])) for k in ("fx", "fy", "cx", "cy")
            )
        elif focal is not None:
            reader.camera_params = _prior_params(params.phone_camera_model, focal, width, height)
        result.append((group, sorted(names), reader))
    return result


def _prior_params(model: str, focal_px: float, width: int, height: int) -> str:
    """COLMAP camera parameters for `model` with a known focal length and a centred principal point."""
    camera = pycolmap.Camera.create_from_model_name(0, model, focal_px, width, height)
    return camera.params_to_string()


# ---------------------------------------------------------------------------- pairs


def choose_pairs(database: Path, params: SfmParams) -> list[tuple[str, str]]:
    """Sequential neighbours + retrieved look-alikes for phone images, and the depth frames' pairs."""
    with pycolmap.Database.open(database) as db:
        images = sorted(db.read_all_images(), key=lambda image: image.name)
        descriptors = [_descriptors(db, image.image_id) for image in images]
    names = [image.name for image in images]
    phone = [i for i, name in enumerate(names) if name.startswith(f"{PHONE}/")]
    depth = [i for i, name in enumerate(names) if name.startswith(f"{DEPTH}/")]
    similarity = global_similarity(descriptors, params)
    overlap = params.sequential_overlap
    pairs: set[tuple[int, int]] = set()
    for rank, i in enumerate(phone):
        pairs.update((i, j) for j in phone[rank + 1 : rank + 1 + overlap])
        window = set(phone[max(0, rank - overlap) : rank + overlap + 1])
        retrieved = [j for j in _most_similar(similarity[i], phone) if j not in window]
        pairs.update((min(i, j), max(i, j)) for j in retrieved[: params.retrieval_neighbors])
    for i in depth:
        ranked = _most_similar(similarity[i], phone)
        chosen = ranked if params.depth_pairs == 0 else ranked[: params.depth_pairs]
        pairs.update((min(i, j), max(i, j)) for j in chosen)
    return [(names[i], names[j]) for i, j in sorted(pairs)]


def _most_similar(similarity: np.ndarray, candidates: list[int]) -> list[int]:
    """`candidates` ordered by decreasing similarity (ties by index, so the order is reproducible)."""
    return sorted(candidates, key=lambda j: (-similarity[j], j))


def _descriptors(db: pycolmap.Database, image_id: int) -> np.ndarray:
    data = np.asarray(db.read_descriptors(image_id).data, dtype=np.float32)
    return data / np.maximum(np.linalg.norm(data, axis=1, keepdims=True), 1e-12)


def global_similarity(descriptors: list[np.ndarray], params: SfmParams) -> np.ndarray:
    """Cosine similarity of VLAD image descriptors built on a vocabulary from these images.

    No vocabulary tree can be downloaded here, and one trained on other scenes would be no better
    for a tiller in front of a marker wall than one clustered from the capture's own SIFT.
    """
    rng = np.random.default_rng(params.seed)
    sample = np.concatenate(
        [
            d[
                rng.choice(
                    len(d), min(len(d), params.retrieval_descriptors_per_image), replace=False
                )
            ]
            for d in descriptors
            if len(d)
        ]
    )
    words = _kmeans(sample, params.retrieval_words, rng)
    vlad = np.stack([_vlad(d, words) for d in descriptors])
    return vlad @ vlad.T


def _kmeans(
    points: np.ndarray, k: int, rng: np.random.Generator, iterations: int = 15
) -> np.ndarray:
    """Spherical k-means (unit vectors, cosine assignment) with a seeded start: deterministic."""
    centres = points[rng.choice(len(points), min(k, len(points)), replace=False)].astype(np.float64)
    points = points.astype(np.float64)
    for _ in range(iterations):
        labels = np.argmax(points @ centres.T, axis=1)
        for word in range(len(centres)):
            members = points[labels == word]
            if len(members):
                mean = members.sum(axis=0)
                centres[word] = mean / max(np.linalg.norm(mean), 1e-12)
    return centres.astype(np.float32)


def _vlad(descriptors: np.ndarray, words: np.ndarray) -> np.ndarray:
    """VLAD with intra- and power normalisation, L2-normalised (zero vector for no features)."""
    vlad = np.zeros_like(words)
    if len(descriptors):
        labels = np.argmax(descriptors @ words.T, axis=1)
        np.add.at(vlad, labels, descriptors - words[labels])
    vlad /= np.maximum(np.linalg.norm(vlad, axis=1, keepdims=True), 1e-12)
    flat = np.sign(vlad) * np.sqrt(np.abs(vlad))
    return (flat / max(np.linalg.norm(flat), 1e-12)).ravel()


# ---------------------------------------------------------------------------- matching and mapping


def match_pairs(
    database: Path,
    pairs: list[tuple[str, str]] | None,
    work_dir: Path,
    params: SfmParams,
    threads: int,
) -> None:
    """Match and geometrically verify the chosen pairs (all pairs when `pairs` is None)."""
    matching = pycolmap.FeatureMatchingOptions(num_threads=threads, use_gpu=False)
    verification = pycolmap.TwoViewGeometryOptions()
    verification.ransac.random_seed = params.seed
    if pairs is None:
        pycolmap.match_exhaustive(
            database,
            matching_options=matching,
            verification_options=verification,
            device=pycolmap.Device.cpu,
        )
        return
    pair_file = work_dir / "pairs.txt"
    pair_file.write_text("".join(f"{a} {b}\n" for a, b in pairs))
    pycolmap.match_image_pairs(
        database,
        matching_options=matching,
        pairing_options=pycolmap.ImportedPairingOptions(match_list_path=os.fspath(pair_file)),
        verification_options=verification,
        device=pycolmap.Device.cpu,
    )


def map_largest_model(
    database: Path,
    image_dir: Path,
    work_dir: Path,
    camera_ids: dict[str, list[int]],
    params: SfmParams,
    threads: int,
) -> pycolmap.Reconstruction:
    """Incremental mapping; the model with the most registered images is kept.

    RANSAC and the mapper are seeded; Ceres bundle adjustment sums residuals in thread order when
    it runs on several threads, so `deterministic_mapping` runs the mapper on one thread.
    """
    threads = 1 if params.deterministic_mapping else threads
    options = pycolmap.IncrementalPipelineOptions(
        num_threads=threads, random_seed=params.seed, extract_colors=True
    )
    options.mapper.num_threads = threads
    options.mapper.random_seed = params.seed
    options.triangulation.random_seed = params.seed
    options.constant_cameras = fixed_cameras(camera_ids, params)
    models_dir = work_dir / "models"
    models_dir.mkdir(exist_ok=True)
    models = pycolmap.incremental_mapping(database, image_dir, models_dir, options=options)
    if not models:
        return pycolmap.Reconstruction()
    return max(models.values(), key=lambda model: (model.num_reg_images(), model.num_points3D()))


def refine_robustly(
    reconstruction: pycolmap.Reconstruction,
    camera_ids: dict[str, list[int]],
    params: SfmParams,
    threads: int,
) -> None:
    """A last global bundle adjustment with a Cauchy loss, in place.

    The mapper's bundle adjustment weighs every observation kept (up to 4 px off) fully, so a tail
    of slightly wrong matches (at silhouettes, on repeated texture) pulls on the poses; a robust
    loss at the scale of SIFT's localisation noise lets the good observations decide.
    """
    if params.final_ba_cauchy_scale_px <= 0 or reconstruction.num_reg_images() < 2:
        return
    options = pycolmap.BundleAdjustmentOptions(print_summary=False)
    options.ceres.loss_function_type = pycolmap.LossFunctionType.CAUCHY
    options.ceres.loss_function_scale = params.final_ba_cauchy_scale_px
    options.ceres.solver_options.num_threads = 1 if params.deterministic_mapping else threads
    config = pycolmap.BundleAdjustmentConfig()
    for image_id in reconstruction.reg_image_ids():
        config.add_image(image_id)
    for camera_id in fixed_cameras(camera_ids, params):
        if camera_id in reconstruction.cameras:
            config.set_constant_cam_intrinsics(camera_id)
    config.fix_gauge(pycolmap.BundleAdjustmentGauge.THREE_POINTS)
    pycolmap.create_default_bundle_adjuster(options, config, reconstruction).solve()
    reconstruction.update_point_3d_errors()


def fixed_cameras(camera_ids: dict[str, list[int]], params: SfmParams) -> set[int]:
    """The cameras whose intrinsics bundle adjustment holds: the depth camera's and the calibrated
    phone's, each where config says fixed (`camera_ids` holds the calibrated phone cameras under
    "phone_calibrated")."""
    fixed: set[int] = set()
    if params.depth_camera_intrinsics == "fixed":
        fixed.update(camera_ids.get(DEPTH, []))
    if params.phone_intrinsics == "fixed":
        fixed.update(camera_ids.get(CALIBRATED_PHONE, []))
    return fixed


def _n_exhaustive(n_images: int) -> int:
    return n_images * (n_images - 1) // 2


# ---------------------------------------------------------------------------- summary and checks


def summarise(
    sample: str,
    reconstruction: pycolmap.Reconstruction,
    manifest: dict[str, Any],
    n_pairs: int,
    n_verified_pairs: int,
    timings: dict[str, float],
    params: SfmParams,
) -> dict[str, Any]:
    """sfm.json: registered/total per group, the depth frames, errors, track length, timings."""
    registered = {reconstruction.images[i].name for i in reconstruction.reg_image_ids()}
    groups = {}
    for group in (PHONE, DEPTH):
        names = [image["name"] for image in manifest["images"] if image["group"] == group]
        groups[group] = {"registered": sum(n in registered for n in names), "total": len(names)}
    depth_frames = [
        {
            "frame": f["frame"],
            "image_name": f["image_name"],
            "registered": f["image_name"] in registered,
        }
        for f in manifest["depth_frames"]
    ]
    total = sum(g["total"] for g in groups.values())
    return {
        "sample": sample,
        "pairing": params.pairing,
        "registered": len(registered),
        "total": total,
        "registered_fraction": len(registered) / total if total else 0.0,
        "groups": groups,
        "depth_frames": depth_frames,
        "depth_frame_registered": any(f["registered"] for f in depth_frames),
        "unregistered": sorted(
            i["name"] for i in manifest["images"] if i["name"] not in registered
        ),
        "cameras": {
            str(camera_id): {
                "model": camera.model.name,
                "width": camera.width,
                "height": camera.height,
                "params": list(camera.params),
            }
            for camera_id, camera in sorted(reconstruction.cameras.items())
        },
        "points3D": reconstruction.num_points3D(),
        "mean_reprojection_error_px": _or_none(reconstruction, "compute_mean_reprojection_error"),
        "mean_track_length": _or_none(reconstruction, "compute_mean_track_length"),
        "mean_observations_per_image": _or_none(
            reconstruction, "compute_mean_observations_per_reg_image"
        ),
        "image_pairs": n_pairs,
        "verified_pairs": n_verified_pairs,
        "timings_s": {k: round(v, 3) for k, v in timings.items()},
    }


def _or_none(reconstruction: pycolmap.Reconstruction, method: str) -> float | None:
    return float(getattr(reconstruction, method)()) if reconstruction.num_reg_images() else None


def check_registration(summary: dict[str, Any], image_dir: Path, params: SfmParams) -> None:
    """Fail, naming the sample and the counts, when too few images or no depth frame registered.

    A capture without depth frames (SfM-only) needs no registered depth frame: its model stays in
    SfM units.
    """
    sample = f"sample {summary['sample']}"
    counts = ", ".join(f"{g}: {v['registered']}/{v['total']}" for g, v in summary["groups"].items())
    if summary["registered_fraction"] < params.min_registered_fraction:
        raise InputError(
            sample,
            f"structure from motion registered only {summary['registered']} of {summary['total']} "
            f"images from {image_dir} ({counts}; at least {params.min_registered_fraction:.0%} "
            "needed)",
            "the views overlap too little or the scene lacks texture: add views between the "
            "existing ones, keep the marker wall in frame, avoid motion blur; or try "
            "sfm.pairing: exhaustive",
        )
    if summary["depth_frames"] and not summary["depth_frame_registered"]:
        raise InputError(
            sample,
            f"no depth-camera colour frame registered in the model ({counts}); the scale comes "
            "from it",
            "take the depth frame from a viewpoint that the phone images also cover, with the "
            "marker wall in view",
        )
