"""Scale from the depth frame: the KDE-peak estimator, the depth pairs, the outputs and the demo."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import open3d as o3d
import pycolmap
import pytest
from scipy.stats import norm

from cereal3d.errors import InputError
from cereal3d.scale.estimate import KdeSettings, estimate_scale, pool_frames
from cereal3d.scale.model import mm_per_sfm_unit_of, scale_point_cloud, scale_sparse_model
from cereal3d.scale.outputs import measure_scale, plot_scale, scale_summary, unscaled_summary
from cereal3d.scale.samples import SampleSettings, collect_depth_points
from cereal3d.evaluation.scale import scale_error
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[2]
SCALE_CONFIG = default_config()["scale"]
KDE = KdeSettings.from_config(SCALE_CONFIG)
SAMPLING = SampleSettings.from_config(SCALE_CONFIG)
TRUE_K = 0.0123  # SfM units per mm in the synthetic sets


def gaussian_ratios(n: int, noise_rel: float, k: float = TRUE_K) -> np.ndarray:
    """n ratios whose relative noise has exactly a Gaussian shape (normal quantiles), so that a
    test measures the estimator, not the luck of one random draw."""
    return k * (1 + noise_rel * norm.ppf((np.arange(n) + 0.5) / n))


def with_gross_outliers(inliers: np.ndarray, share: float, seed: int) -> np.ndarray:
    """Add gross outliers (uniform over 0.3-3x the true ratio) so they are `share` of the set."""
    rng = np.random.default_rng(seed)
    n_out = round(len(inliers) * share / (1 - share))
    return rng.permutation(np.concatenate([inliers, TRUE_K * rng.uniform(0.3, 3.0, n_out)]))


# ---------------------------------------------------------------- estimator on synthetic ratios
def test_peak_within_0p1_percent_with_30_percent_outliers_and_2_percent_noise():
    ratios = with_gross_outliers(gaussian_ratios(2100, 0.02), 0.30, seed=1)
    estimate = estimate_scale(ratios, KDE, "synthetic")
    assert abs(estimate.sfm_units_per_mm / TRUE_K - 1) <= 0.001
    assert estimate.mm_per_sfm_unit == pytest.approx(1 / estimate.sfm_units_per_mm)
    assert "bimodal" not in estimate.flags


def test_bootstrap_ci_is_deterministic_and_brackets_the_peak():
    rng = np.random.default_rng(7)
    ratios = with_gross_outliers(TRUE_K * (1 + 0.005 * rng.standard_normal(800)), 0.2, seed=2)
    first, second = (estimate_scale(ratios, KDE, "synthetic") for _ in range(2))
    assert first == second
    assert first.ci_low_mm_per_sfm_unit < first.mm_per_sfm_unit < first.ci_high_mm_per_sfm_unit


def test_bootstrap_ci_covers_the_true_scale_in_most_draws():
    covered = 0
    for seed in range(20):
        rng = np.random.default_rng(100 + seed)
        inliers = TRUE_K * (1 + 0.005 * rng.standard_normal(300))
        estimate = estimate_scale(with_gross_outliers(inliers, 0.2, seed), KDE, "synthetic")
        covered += estimate.ci_low_mm_per_sfm_unit < 1 / TRUE_K < estimate.ci_high_mm_per_sfm_unit
    assert covered >= 16  # nominal 95 %: fewer than 16 of 20 has probability 0.3 %


def test_bandwidth_grid_follows_the_spread_of_the_data():
    ratios = with_gross_outliers(gaussian_ratios(1000, 0.01), 0.2, seed=3)
    small, large = estimate_scale(ratios, KDE, "a"), estimate_scale(1000 * ratios, KDE, "b")
    assert large.bandwidth_sfm_units_per_mm == pytest.approx(
        1000 * small.bandwidth_sfm_units_per_mm
    )
    assert large.sfm_units_per_mm == pytest.approx(1000 * small.sfm_units_per_mm, rel=1e-6)
    assert not small.bandwidth_at_grid_edge


def test_bimodal_ratio_set_is_flagged():
    near, far = gaussian_ratios(600, 0.005), gaussian_ratios(300, 0.01, k=1.5 * TRUE_K)
    estimate = estimate_scale(with_gross_outliers(np.concatenate([near, far]), 0.1, 4), KDE, "x")
    assert "bimodal" in estimate.flags


def test_wide_ci_is_flagged():
    rng = np.random.default_rng(5)
    estimate = estimate_scale(TRUE_K * (1 + 0.08 * rng.standard_normal(60)), KDE, "synthetic")
    assert estimate.ci_width_rel > KDE.max_ci_width_rel
    assert "ci_too_wide" in estimate.flags


def test_too_few_points_is_a_clear_error():
    with pytest.raises(InputError, match=r"sample D09.*only 12 sparse points.*min_points"):
        estimate_scale(gaussian_ratios(12, 0.01), KDE, "sample D09")


def test_frames_that_disagree_are_flagged_and_pooled():
    agree = {"frame_000": gaussian_ratios(400, 0.005), "frame_001": gaussian_ratios(300, 0.005)}
    pooled = pool_frames(agree, KDE, "D01")
    assert "frames_disagree" not in pooled.flags
    assert [f.frame for f in pooled.frames] == ["frame_000", "frame_001"]
    assert abs(pooled.pooled.sfm_units_per_mm / TRUE_K - 1) < 0.001

    disagree = {**agree, "frame_001": gaussian_ratios(300, 0.005, k=1.03 * TRUE_K)}
    pooled = pool_frames(disagree, KDE, "D01")
    assert "frames_disagree" in pooled.flags
    assert pooled.max_frame_deviation_rel > KDE.max_frame_disagreement_rel


# ---------------------------------------------------------------- depth pairs from an SfM model
WIDTH, HEIGHT, FOCAL_PX = 320, 240, 300.0
BAR_COLUMNS = (150, 170)  # a 400 mm-deep vertical bar (a stem) in front of the 600 mm wall
EDGE_BAND_PX = 3  # the sensor gives no depth this close to the bar's silhouette ...
FLYING_ROWS = (100, 140)  # ... except here, where it reports a mix of wall and bar


def true_depth_mm(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """z-depth of the scene through pixel positions (u, v) (COLMAP convention): a wall tilted
    about the vertical axis, and the bar."""
    x_over_z = (u - WIDTH / 2) / FOCAL_PX
    wall = 600.0 / (1 - 0.2 * x_over_z)
    in_bar = (u >= BAR_COLUMNS[0]) & (u < BAR_COLUMNS[1])
    return np.where(in_bar, 400.0, wall)


def sensor_depth_png(path: Path, rng: np.random.Generator) -> Path:
    """What a ToF sensor reports: noisy depth, no return at the silhouette band except for a
    strip of flying pixels, and sparse dropouts."""
    v, u = np.mgrid[0:HEIGHT, 0:WIDTH] + 0.5
    depth = true_depth_mm(u, v) + 0.5 * rng.standard_normal(u.shape)
    column = np.arange(WIDTH)
    band = np.zeros(WIDTH, bool)
    for edge in BAR_COLUMNS:
        band |= np.abs(column - edge + 0.5) < EDGE_BAND_PX
    depth[:, band] = 0
    rows = slice(*FLYING_ROWS)
    left = column[band & (column < BAR_COLUMNS[0])]
    depth[rows, left] = np.linspace(580, 420, len(left))
    depth[rng.random(depth.shape) < 0.002] = 0
    cv2.imwrite(str(path), np.round(depth).astype(np.uint16))
    return path


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q *= np.sign(np.diag(r))
    return q * np.linalg.det(q)


def planted_points(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Observation pixels by what they should become: kept, or rejected for a reason."""

    def pixels(n, u_range, v_range):
        return np.stack([rng.uniform(*u_range, n), rng.uniform(*v_range, n)], axis=1)

    return {
        "kept": np.concatenate(
            [pixels(300, (8, 140), (8, 232)), pixels(100, (180, 312), (8, 232))]
        ),
        "flying": pixels(
            20, (BAR_COLUMNS[0] - EDGE_BAND_PX + 0.6, BAR_COLUMNS[0] - 1.6), (104, 136)
        ),
        "silhouette_band": pixels(20, (BAR_COLUMNS[1] - 2, BAR_COLUMNS[1] + 2), (8, 232)),
        "outside_image": pixels(10, (0.01, 0.1), (8, 232)),
        "reprojection_error": pixels(15, (20, 130), (20, 220)),
        "behind_camera": pixels(5, (20, 130), (20, 220)),
    }


def hand_built_model(
    tmp_path: Path, k: float, seed: int = 0
) -> tuple[pycolmap.Reconstruction, dict]:
    """An SfM model (arbitrary similarity frame, k SfM units per mm) whose depth-camera image
    sees the planted points, and its depth frame's manifest entry."""
    rng = np.random.default_rng(seed)
    planted = planted_points(rng)
    pixels = np.concatenate(list(planted.values()))
    z_mm = true_depth_mm(pixels[:, 0], pixels[:, 1])
    rays = np.stack(
        [
            (pixels[:, 0] - WIDTH / 2) / FOCAL_PX,
            (pixels[:, 1] - HEIGHT / 2) / FOCAL_PX,
            np.ones(len(pixels)),
        ],
        axis=1,
    )
    camera_mm = rays * z_mm[:, None]
    start = sum(len(p) for name, p in planted.items() if name not in ("behind_camera",))
    camera_mm[start:] *= -1  # the last group lies behind the camera
    observed = pixels + 0.1 * rng.standard_normal(pixels.shape)
    bad = slice(start - len(planted["reprojection_error"]), start)
    observed[bad] += 5.0  # observations 7 px from where their points project

    rotation, offset = random_rotation(rng), rng.normal(0, 3, 3)
    world_sfm = k * camera_mm @ rotation.T + offset  # x_sfm = k Q x_cam_mm + b
    camera = pycolmap.Camera(
        model="PINHOLE",
        width=WIDTH,
        height=HEIGHT,
        params=[FOCAL_PX, FOCAL_PX, WIDTH / 2, HEIGHT / 2],
        camera_id=1,
    )
    model = pycolmap.Reconstruction()
    model.add_camera_with_trivial_rig(camera)
    image = pycolmap.Image(
        name="depth/frame_000.color.jpg", keypoints=observed, camera_id=1, image_id=1
    )
    cam_from_world = pycolmap.Rigid3d(pycolmap.Rotation3d(rotation.T), -rotation.T @ offset)
    model.add_image_with_trivial_frame(image, cam_from_world)
    for index, xyz in enumerate(world_sfm):
        track = pycolmap.Track()
        track.add_element(1, index)
        model.add_point3D(xyz, track)
    depth = sensor_depth_png(tmp_path / "frame_000.depth.png", rng)
    frame = {
        "frame": "frame_000",
        "image_name": image.name,
        "depth": str(depth),
        "color": str(tmp_path / "frame_000.color.jpg"),
        "width": WIDTH,
        "height": HEIGHT,
    }
    return model, frame, {name: len(p) for name, p in planted.items()}


def test_depth_pairs_give_the_true_ratio_and_reject_bad_points_by_reason(tmp_path):
    k = 0.0042
    model, frame, planted = hand_built_model(tmp_path, k)
    (points,), unregistered = collect_depth_points(model, [frame], SAMPLING, "D01")
    assert unregistered == []
    assert points.n_observed == sum(planted.values())
    assert np.all(np.abs(points.sfm_units_per_mm / k - 1) < 0.01)  # 0.5 mm noise at 400-700 mm
    assert planted["kept"] * 0.95 <= len(points.sfm_depth) <= planted["kept"]
    rejected = points.rejected
    assert rejected["behind_camera"] == planted["behind_camera"]
    assert rejected["reprojection_error"] == planted["reprojection_error"]
    assert rejected["outside_image"] == planted["outside_image"]
    edge_like = rejected["invalid_depth"] + rejected["near_invalid_depth"] + rejected["depth_edge"]
    assert edge_like >= planted["flying"] + planted["silhouette_band"]
    assert rejected["depth_edge"] > 0
    estimate = estimate_scale(points.sfm_units_per_mm, KDE, "D01")
    assert abs(estimate.mm_per_sfm_unit * k - 1) < 0.001


def unregistered(frame: dict) -> tuple[dict, str]:
    missing = {**frame, "image_name": "depth/frame_001.color.jpg"}
    return missing, r"sample D02: no depth-camera colour frame is registered.*frame_001.color.jpg"


def all_invalid(frame: dict) -> tuple[dict, str]:
    cv2.imwrite(frame["depth"], np.zeros((HEIGHT, WIDTH), np.uint16))
    return frame, rf"sample D02: {frame['depth']}: every pixel .* invalid"


def not_aligned(frame: dict) -> tuple[dict, str]:
    cv2.imwrite(frame["depth"], np.full((576, 640), 600, np.uint16))  # raw NFOV, not transformed
    expected = rf"colour frame is {WIDTH}x{HEIGHT}.*transformed depth"
    return frame, rf"sample D02: {frame['depth']}: depth is 640x576 but its {expected}"


@pytest.mark.parametrize(
    "spoil",
    [unregistered, all_invalid, not_aligned],
    ids=["no_depth_frame_registered", "depth_all_invalid", "depth_not_aligned"],
)
def test_bad_depth_input_is_a_clear_error_naming_sample_and_file(tmp_path, spoil):
    model, frame, _ = hand_built_model(tmp_path, 0.0042)
    frame, message = spoil(frame)
    with pytest.raises(InputError, match=message):
        collect_depth_points(model, [frame], SAMPLING, "D02")


# ---------------------------------------------------------------- outputs
def test_scale_summary_accounts_for_every_observed_point(tmp_path):
    model, frame, planted = hand_built_model(tmp_path, 0.0042)
    result = measure_scale(model, [frame], SCALE_CONFIG, "D01")
    summary = scale_summary(result)
    assert summary["n_used"] + sum(summary["n_rejected"].values()) == summary["n_observed"]
    assert summary["n_observed"] == sum(planted.values())
    assert summary["mm_per_sfm_unit"] == pytest.approx(1 / 0.0042, rel=1e-3)
    ci = summary["ci"]
    assert ci["low_mm_per_sfm_unit"] < summary["mm_per_sfm_unit"] < ci["high_mm_per_sfm_unit"]
    (entry,) = summary["frames"]
    assert entry["mm_per_sfm_unit"] == summary["mm_per_sfm_unit"]
    assert entry["depth"] == frame["depth"]
    plot_scale(result, tmp_path / "kde.png")
    assert cv2.imread(str(tmp_path / "kde.png")).shape[1] > 1000


def test_actual_size_models_are_the_sfm_models_times_mm_per_sfm_unit(tmp_path):
    model, _, _ = hand_built_model(tmp_path, 0.0042)
    sparse = tmp_path / "sparse"
    sparse.mkdir()
    model.write_binary(str(sparse))
    rng = np.random.default_rng(0)
    cloud = o3d.t.geometry.PointCloud(
        o3d.core.Tensor(rng.normal(0, 2, (500, 3)).astype(np.float32))
    )
    cloud.point.colors = o3d.core.Tensor(rng.integers(0, 255, (500, 3), dtype=np.uint8))
    cloud.point.normals = o3d.core.Tensor(rng.normal(0, 1, (500, 3)).astype(np.float32))
    o3d.t.io.write_point_cloud(str(tmp_path / "fused.ply"), cloud)
    mm = 1 / 0.0042

    assert scale_point_cloud(tmp_path / "fused.ply", tmp_path / "model.ply", mm) == 500
    scaled = o3d.t.io.read_point_cloud(str(tmp_path / "model.ply"))
    np.testing.assert_allclose(
        scaled.point.positions.numpy(), cloud.point.positions.numpy() * mm, rtol=1e-6, atol=1e-4
    )
    np.testing.assert_array_equal(scaled.point.colors.numpy(), cloud.point.colors.numpy())
    np.testing.assert_allclose(scaled.point.normals.numpy(), cloud.point.normals.numpy())

    scale_sparse_model(sparse, tmp_path / "models" / "D01_sparse", mm)
    scaled_model = pycolmap.Reconstruction(str(tmp_path / "models" / "D01_sparse"))
    for point_id, point in model.points3D.items():
        np.testing.assert_allclose(scaled_model.points3D[point_id].xyz, point.xyz * mm, rtol=1e-9)
    before, after = model.images[1], scaled_model.images[1]
    np.testing.assert_allclose(
        after.projection_center(), before.projection_center() * mm, rtol=1e-9
    )
    # the scaled model still projects its points where they were observed
    first = 1  # a point in front of the camera (planted first)
    np.testing.assert_allclose(
        after.project_point(scaled_model.points3D[first].xyz),
        before.project_point(model.points3D[first].xyz),
        atol=1e-6,
    )


# ---------------------------------------------------------------- end to end on a simulated capture
@pytest.mark.slow
def test_scale_within_0p5_percent_on_simulated_capture(small_sfm, small_capture):
    reconstruction, manifest = small_sfm.result.reconstruction, small_sfm.manifest
    result = measure_scale(reconstruction, manifest["depth_frames"], SCALE_CONFIG, "T01")
    summary = scale_summary(result)
    error = scale_error(summary, reconstruction, small_capture / "truth" / "cameras.json")
    assert abs(error.error_rel) <= 0.005
    assert summary["n_used"] >= SCALE_CONFIG["min_points"]
    assert "model_size_implausible" not in summary["flags"]  # 1636 mm when measured


def test_the_scaled_model_size_is_reported_and_a_depth_unit_slip_is_flagged(tmp_path):
    k = 0.0042
    model, frame, _ = hand_built_model(tmp_path, k)
    xyz_mm = np.array([p.xyz for p in model.points3D.values()]) / k
    result = measure_scale(model, [frame], SCALE_CONFIG, "D01")
    centred = xyz_mm - np.median(xyz_mm, axis=0)
    true_extent = np.ptp(np.percentile(centred @ np.linalg.svd(centred)[2][0], [5, 95]))
    assert result.scene_extent_mm == pytest.approx(true_extent, rel=0.01)
    assert "model_size_implausible" not in scale_summary(result)["flags"]
    depth = cv2.imread(frame["depth"], cv2.IMREAD_UNCHANGED)
    cv2.imwrite(frame["depth"], np.round(depth / 10.0).astype(np.uint16))  # exported in cm
    slipped = scale_summary(measure_scale(model, [frame], SCALE_CONFIG, "D01"))
    assert slipped["scene_extent_mm"] == pytest.approx(true_extent / 10, rel=0.05)
    assert "model_size_implausible" in slipped["flags"]


def test_a_sample_without_a_depth_frame_has_no_model_in_mm():
    with pytest.raises(InputError, match="no depth frame: model left in SfM units: it has no size in mm"):
        mm_per_sfm_unit_of(unscaled_summary("S1"), "S1")
