"""The network's maps, CenterNet targets, FairMOT's losses and decoding: shapes, known values, round trips."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.perception.decode import decode
from ari_twin.perception.losses import FairMOTLoss, focal_loss, masked_l1
from ari_twin.perception.network import LANDMARKS, PRESETS, FairMOTNet, NetworkConfig, fused_for_inference
from ari_twin.perception.targets import (
    LandmarkEncoding,
    build_targets,
    draw_gaussian,
    gaussian_radius,
    paint_offsets,
)


@pytest.mark.parametrize("preset", ["light", "light-pose", "resnet18", "resnet34"])
def test_every_preset_maps_an_image_to_stride_4_heads(preset):
    net = FairMOTNet(PRESETS[preset]).eval()
    with torch.no_grad():
        out = net(torch.rand(1, 3, 64, 96))
    channels = {
        "heatmap": 1,
        "box": 4,
        "offset": 2,
        "embedding": 128,
        "landmarks": 18,
        "landmark_offset": 36 if preset == "light-pose" else 2,
        "joints": 36,
    }
    assert {k: tuple(v.shape) for k, v in out.items()} == {k: (1, c, 16, 24) for k, c in channels.items()}
    assert torch.sigmoid(out["heatmap"]).mean() < 0.2  # the heatmap prior starts near 0.1


def test_bad_images_and_configs_are_refused():
    with pytest.raises(ConfigError, match="multiples of 32"):
        FairMOTNet()(torch.rand(1, 3, 50, 96))
    with pytest.raises(ConfigError, match="widths and blocks must be 4 positive"):
        FairMOTNet(NetworkConfig(blocks=(1, 0, 1, 1)))
    with pytest.raises(ConfigError, match="pose_layers must be >= 1"):
        FairMOTNet(NetworkConfig(pose_layers=0))


def test_the_pose_trunk_takes_its_own_width_and_depth():
    net = FairMOTNet(NetworkConfig(pose_head=20, pose_layers=3))
    convs = [m for m in net.trunks["pose"] if isinstance(m, torch.nn.Conv2d)]
    assert [(c.in_channels, c.out_channels) for c in convs] == [(32, 20), (20, 20), (20, 20)]
    assert net.heads["landmarks"].in_channels == 20 and net.heads["heatmap"].in_channels == 32


def test_gaussian_radius_and_painting_known_values():
    assert gaussian_radius(10, 10) == pytest.approx((-28 + np.sqrt(28**2 + 4 * 2.8 * 30)) / 2)
    heat = np.zeros((5, 6), np.float32)
    draw_gaussian(heat, (0, 2), 1)  # at the left border: clipped
    assert heat[2, 0] == 1.0 and heat[2, 1] == pytest.approx(np.exp(-1 / (2 * 0.5**2))) and heat[:, 3:].sum() == 0
    before = heat.copy()
    draw_gaussian(heat, (5, 4), 2)
    assert np.all(heat >= before) and heat[4, 5] == 1.0


def _person(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """A person's landmarks on a 3 x 6 grid inside its box (each in a cell of its own)."""
    marks = np.zeros((LANDMARKS, 3), np.float32)
    j = np.arange(LANDMARKS)
    marks[:, 0] = x0 + 3 + (j % 3) * (x1 - x0 - 6) / 2
    marks[:, 1] = y0 + 3 + (j // 3) * (y1 - y0 - 6) / 5
    marks[:, 2] = 2
    marks[5, 2] = 0  # one landmark out of view
    return marks


def test_targets_encode_a_person_at_its_centre_cell_and_ignore_the_hidden_one():
    boxes = np.array([[8, 8, 40, 72], [60, 10, 90, 60], [-30, 0, -2, 40]], np.float32)
    marks = np.stack([_person(*b) for b in boxes])
    t = build_targets((64, 96), boxes, np.array([3, 4, 5]), marks, np.array([False, True, False]))
    assert t.mask.tolist()[:3] == [1, 0, 0] and t.identity[0] == 3
    assert t.heatmap[0, 10, 6] == 1.0 and t.heatmap.max() == 1.0 and (t.heatmap == 1).sum() == 1
    assert t.index[0] == 10 * 24 + 6
    np.testing.assert_allclose(t.box[0], [4, 8, 4, 8])
    np.testing.assert_allclose(t.offset[0], [0, 0])
    assert t.ignore[0, 5, 17] == 1 and t.ignore[0, 10, 6] == 0  # the hidden person's region, not the counted one
    np.testing.assert_allclose(t.joints[0, :2], marks[0, 0, :2] / 4 - [6, 10])
    assert t.joints_mask[0].reshape(18, 2)[:, 0].tolist() == [1.0] * 5 + [0.0] + [1.0] * 12
    assert t.landmark_heatmap[0].max() == 1.0 and t.landmark_heatmap[5].max() == 0.0


@pytest.mark.parametrize(("radius", "support", "of_radius_2"), [(None, 9, 2), (3, 3, 2), (1, 1, 1), (0, 0, 0)])
def test_landmark_gaussians_take_the_persons_radius_or_the_cap_if_less(radius, support, of_radius_2):
    box = np.array([[100, 20, 200, 240]], np.float32)  # 25 x 55 cells: the person's radius 9
    marks = np.zeros((1, LANDMARKS, 3), np.float32)
    marks[0, 0] = (150.0, 130.0, 2)  # the nose in cell (37, 32)
    assert int(gaussian_radius(55, 25)) == 9
    t = build_targets((256, 320), box, np.array([0]), marks, np.array([False]), LandmarkEncoding(radius=radius))
    rows, cols = np.nonzero(t.landmark_heatmap[0])
    assert t.landmark_heatmap[0, 32, 37] == 1.0
    assert max(np.abs(rows - 32).max(), np.abs(cols - 37).max()) == support
    assert LandmarkEncoding(radius=radius).heatmap_radius(2) == of_radius_2


def test_offset_loss_weights_are_the_landmarks_gaussian_or_uniform():
    box = np.array([[100, 20, 200, 240]], np.float32)  # the person's radius 9: reach and landmark radius 3
    marks = np.zeros((1, LANDMARKS, 3), np.float32)
    marks[0, 0] = (150.0, 130.0, 2)  # the nose in cell (37, 32)
    weighted = build_targets((256, 320), box, np.array([0]), marks, np.array([False]))
    weight = weighted.landmark_offset_mask[0, 0]
    sigma = 7 / 6  # radius 3: diameter 7 / 6
    expected = {(32, 37): 1.0, (32, 38): np.exp(-1 / (2 * sigma**2)), (34, 37): np.exp(-4 / (2 * sigma**2))}
    for cell, value in expected.items():
        assert weight[cell] == pytest.approx(value, rel=1e-6)
    assert weight[32, 38] == pytest.approx(0.6926, abs=1e-4) and weight[29, 34] == pytest.approx(0.0013, abs=1e-4)
    np.testing.assert_allclose(weight, weighted.landmark_heatmap[0], rtol=1e-6)  # one person: its Gaussian
    uniform = build_targets(
        (256, 320), box, np.array([0]), marks, np.array([False]), LandmarkEncoding(offset_weights="uniform")
    )
    assert set(np.unique(uniform.landmark_offset_mask[0])) == {0.0, 1.0}
    np.testing.assert_array_equal(uniform.landmark_offset_mask[0, 0] > 0, weight > 0)  # the same 7 x 7 cells
    with pytest.raises(ConfigError, match="unknown offset_weights 'cosine'; valid: gaussian, uniform"):
        LandmarkEncoding(offset_weights="cosine")


def test_a_weighted_masked_l1_is_the_weighted_mean_error():
    prediction, target = torch.tensor([[1.0, 4.0, 9.0]]), torch.zeros(1, 3)
    weight = torch.tensor([[1.0, 0.5, 0.0]])
    assert float(masked_l1(prediction, target, weight)) == pytest.approx((1.0 + 2.0) / 1.5)


def test_focal_loss_is_small_for_a_right_map_and_ignores_masked_negatives():
    target = torch.zeros(1, 1, 8, 8)
    target[0, 0, 3, 4] = 1.0
    right = torch.where(target == 1, torch.tensor(9.0), torch.tensor(-9.0))
    assert focal_loss(right, target) < 1e-3 < focal_loss(torch.zeros_like(target), target)
    wrong = right.clone()
    wrong[0, 0, 0, 0] = 9.0  # a false peak
    ignore = torch.zeros_like(target)
    ignore[0, 0, 0, 0] = 1.0
    assert focal_loss(wrong, target) > 1.0 and focal_loss(wrong, target, ignore) < 1e-3


def _perfect_outputs(t, shape: tuple[int, int], per_landmark: bool = False) -> dict[str, torch.Tensor]:
    """Network maps that say exactly what the targets say (a landmark offset map shared, or one per landmark;
    a shared map holds the offset of the last landmark set at a cell)."""
    h, w = shape[0] // 4, shape[1] // 4
    out = {
        "heatmap": torch.full((1, 1, h, w), -9.0),
        "box": torch.zeros(1, 4, h * w),
        "offset": torch.zeros(1, 2, h * w),
        "embedding": torch.zeros(1, 8, h * w),
        "joints": torch.zeros(1, 36, h * w),
        "landmarks": torch.full((1, LANDMARKS, h * w), -9.0),
    }
    for k in np.flatnonzero(t.mask):
        cell = t.index[k]
        out["heatmap"].view(-1)[cell] = 9.0
        out["box"][0, :, cell] = torch.from_numpy(t.box[k])
        out["offset"][0, :, cell] = torch.from_numpy(t.offset[k])
        out["embedding"][0, k, cell] = 1.0
        out["joints"][0, :, cell] = torch.from_numpy(t.joints[k])
    out["landmarks"].view(-1)[torch.from_numpy(t.landmark_heatmap.ravel() == 1)] = 9.0
    offsets = torch.from_numpy(t.landmark_offset)  # (18, 2, h, w)
    if per_landmark:
        out["landmark_offset"] = offsets.reshape(1, 2 * LANDMARKS, h * w)
    else:
        shared = torch.zeros(2, h, w)
        for j in range(LANDMARKS):
            shared = torch.where(torch.from_numpy(t.landmark_offset_mask[j]) > 0, offsets[j], shared)
        out["landmark_offset"] = shared.reshape(1, 2, h * w)
    return {k: v.view(1, v.shape[1], h, w) for k, v in out.items()}


@pytest.mark.parametrize(("per_landmark", "reach"), [(False, 0), (True, 3)])
def test_decoding_perfect_maps_gives_back_the_boxes_and_landmarks(per_landmark, reach):
    boxes = np.array([[8.5, 8.25, 40.0, 72.0], [50.0, 4.0, 90.0, 60.0]], np.float32)
    marks = np.stack([_person(*b) for b in boxes])
    t = build_targets((64, 96), boxes, np.array([0, 1]), marks, np.array([False, False]), LandmarkEncoding(reach))
    (found,) = decode(_perfect_outputs(t, (64, 96), per_landmark))
    order = np.argsort(found.boxes[:, 0])
    np.testing.assert_allclose(found.boxes[order], boxes, atol=1e-4)
    assert np.allclose(found.scores, torch.sigmoid(torch.tensor(9.0)).item())
    visible = marks[..., 2] > 0
    np.testing.assert_allclose(found.landmarks[order][visible], marks[..., :2][visible], atol=1e-4)
    in_crop = visible & (marks[..., 1] < 64)  # the first person's feet are below the crop: regressed, score 0
    assert (found.landmark_scores[order][in_crop] > 0.9).all() and (found.landmark_scores[order][~in_crop] == 0).all()
    np.testing.assert_allclose(np.linalg.norm(found.embeddings, axis=1), 1.0, atol=1e-6)


def test_an_offset_per_landmark_places_landmarks_that_share_a_cell_where_one_shared_offset_cannot():
    boxes = np.array([[20.0, 8.0, 44.0, 60.0]], np.float32)
    marks = _person(*boxes[0])[None]
    marks[0, :5, :2] = [[30.2, 12.3], [29.1, 13.6], [31.7, 13.4], [28.4, 14.9], [31.5, 15.5]]  # a face in one cell
    t = build_targets((64, 96), boxes, np.array([0]), marks, np.array([False]), LandmarkEncoding(reach=0))
    assert (t.landmark_offset_mask[:5].sum(axis=(1, 2, 3)) == 1).all()
    assert len({int(np.flatnonzero(t.landmark_offset_mask[j])[0]) for j in range(5)}) == 1
    targets = {k: torch.from_numpy(v)[None] for k, v in t.as_dict().items()}
    loss = FairMOTLoss(identities=2, embedding=8)
    set_ = t.landmark_offset_mask[:, 0] > 0  # (18, h, w)
    face = t.landmark_offset[:5].transpose(0, 2, 3, 1)[set_[:5]]  # (5, 2)
    shared_error = np.abs(face - face[-1]).sum() / (2 * set_.sum())  # the shared map holds the last one's
    errors = {}
    for per_landmark in (False, True):
        out = _perfect_outputs(t, (64, 96), per_landmark)
        (found,) = decode(out)
        errors[per_landmark] = np.abs(found.landmarks[0, :5] - marks[0, :5, :2]).max()
        expected = 0.0 if per_landmark else shared_error
        assert loss(out, targets)[1]["landmark_offset"] == pytest.approx(expected, abs=1e-6)
    assert errors[True] < 1e-4 < 1.0 < errors[False]


def test_landmark_offsets_point_at_the_nearest_landmark_from_every_cell_within_reach():
    offset, mask = np.zeros((2, 10, 12), np.float32), np.zeros((1, 10, 12), np.float32)
    nearest = np.full((10, 12), np.inf)
    first, second = np.array([3.25, 4.5]), np.array([6.75, 4.5])
    paint_offsets(offset, mask, nearest, first, 2)
    assert mask.sum() == 25 and mask[0, 2:7, 1:6].all()
    paint_offsets(offset, mask, nearest, second, 2)
    ys, xs = np.nonzero(mask[0])
    points = np.stack([xs + offset[0, ys, xs], ys + offset[1, ys, xs]], 1)
    nearer_first = np.hypot(*(first - (np.stack([xs, ys], 1) + 0.5)).T) < np.hypot(
        *(second - (np.stack([xs, ys], 1) + 0.5)).T
    )
    np.testing.assert_allclose(points[nearer_first], np.broadcast_to(first, points[nearer_first].shape), atol=1e-6)
    np.testing.assert_allclose(points[~nearer_first], np.broadcast_to(second, points[~nearer_first].shape), atol=1e-6)
    assert mask[0, 2:7, 1:9].all() and mask.sum() == 5 * 8 and nearer_first.sum() == 5 * 4  # columns 1-4: the first
    edge = np.zeros((2, 10, 12), np.float32), np.zeros((1, 10, 12), np.float32), np.full((10, 12), np.inf)
    paint_offsets(*edge, np.array([0.5, 9.5]), 3)  # in the corner: clipped to the map
    assert edge[1].sum() == 4 * 4


@pytest.mark.parametrize("reach", [0, 1, 2])
def test_a_landmark_peak_a_cell_off_decodes_exactly_when_its_offsets_reach_that_far(reach):
    boxes = np.array([[8.0, 8.0, 56.0, 60.0]], np.float32)  # large enough for a Gaussian radius >= 2
    marks = _person(*boxes[0])[None]
    t = build_targets((64, 96), boxes, np.array([0]), marks, np.array([False]), LandmarkEncoding(reach=reach))
    out = _perfect_outputs(t, (64, 96), per_landmark=True)
    out["landmarks"] = torch.roll(out["landmarks"], shifts=(1, 1), dims=(2, 3))  # every peak one cell off diagonally
    (found,) = decode(out)
    error = np.abs(found.landmarks[0] - marks[0, :, :2])[marks[0, :, 2] > 0].max()
    assert (error < 1e-4) if reach >= 1 else (error > 1.0)


def test_a_landmark_read_off_a_neighbouring_cell_is_refined_by_its_own_cells_offset():
    boxes = np.array([[8.0, 8.0, 56.0, 60.0]], np.float32)
    marks = _person(*boxes[0])[None]
    t = build_targets((64, 96), boxes, np.array([0]), marks, np.array([False]), LandmarkEncoding(reach=1))
    out = _perfect_outputs(t, (64, 96), per_landmark=True)
    out["landmarks"] = torch.roll(out["landmarks"], shifts=(1, 1), dims=(2, 3))  # every peak one cell off diagonally
    own = torch.from_numpy(t.landmark_heatmap == 1)  # (18, h, w): each landmark's own cell
    offsets = out["landmark_offset"].view(LANDMARKS, 2, *own.shape[1:])
    points = torch.from_numpy(marks[0, :, :2] / 4)  # [cells]
    halfway = 0.5 * (torch.floor(points) + 0.5 - points)  # (18, 2): halfway to the own cell's centre, still in it
    drift = torch.where(own[:, None], 0.0, halfway[:, :, None, None])  # the neighbours' offsets off by that
    out["landmark_offset"] = (offsets + drift).view(1, 2 * LANDMARKS, *own.shape[1:])
    (found,) = decode(out)
    visible = marks[0, :, 2] > 0
    assert np.abs(found.landmarks[0] - marks[0, :, :2])[visible].max() < 1e-4  # the own cell's exact offset


def test_the_loss_falls_with_training_on_one_crop():
    torch.manual_seed(0)
    boxes = np.array([[8, 8, 40, 60]], np.float32)
    t = build_targets((64, 96), boxes, np.array([0]), _person(*boxes[0])[None], np.array([False]))
    targets = {k: torch.from_numpy(v)[None] for k, v in t.as_dict().items()}
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    loss_fn = FairMOTLoss(identities=3, embedding=8)
    optimiser = torch.optim.Adam([*net.parameters(), *loss_fn.parameters()], lr=3e-3)
    image = torch.rand(1, 3, 64, 96)
    losses = []
    for _ in range(30):
        loss, parts = loss_fn(net(image), targets)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(float(loss.detach()))
    assert set(parts) == {"heatmap", "box", "offset", "joints", "landmarks", "landmark_offset", "identity"}
    assert losses[-1] < 0.5 * losses[0]


def test_folding_batch_norm_keeps_the_outputs():
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 16, 16, 16), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    net.train()
    with torch.no_grad():  # move the running statistics away from their initial values
        for _ in range(3):
            net(torch.rand(2, 3, 64, 96) * 2)
    net.eval()
    fused = fused_for_inference(net)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in fused.modules())
    image = torch.rand(1, 3, 64, 96)
    with torch.no_grad():
        a, b = net(image), fused(image.contiguous(memory_format=torch.channels_last))
    for name in a:
        torch.testing.assert_close(a[name], b[name], atol=1e-4, rtol=1e-4)
