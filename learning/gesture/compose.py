"""Compose a talk's motion from real motion units by the gesture grammar and a speaker's style.

The body's base is a chain of real rest clips (their breathing and head motion), the arms' rest pose the
speaker's (the recorded hanging arms, or a two-link arm holding the wrist at the rest target with the
clips' micro-motion). Each planned gesture becomes a stroke: a real arm unit, time-scaled by the
speaker's tempo, and
- for deictics, iconics and the wave: the unit nearest the lexeme's target (apex wrist offset), turned
  rigidly about the shoulder so that its apex points at the target (the wave adds a forearm swing);
- for beats: a small unit exaggerated by the speaker's amplitude and turned to start at the speaker's beat
  home; now and then the speaker's own signature unit instead.
Strokes of one arm are joined by holds and minimum-jerk transitions when the next is near, by a
retraction to rest, rest and a preparation otherwise. Head nods and shakes and the bow are rotations of
the head bones and of the whole upper body; slow body sway is added last. All angles [rad], times [s].
"""

from __future__ import annotations

import numpy as np

from ari_twin.gesture_retarget.pose_format import POSE_FPS
from ari_twin.learning.gesture.grammar import BEAT, REST_GAP_S, PlannedGesture, plan_gestures
from ari_twin.learning.gesture.mocap_units import (
    FORE_M,
    LEFT_ARM,
    MIRROR,
    RIGHT_ARM,
    UPPER_M,
    ArmUnit,
    MocapLibrary,
    wrist_offsets,
)
from ari_twin.learning.gesture.speakers import REST_TARGETS_M, SpeakerStyle
from ari_twin.learning.gesture.words import Word

TRANSITION_S = 0.33
NEAREST_UNITS = 5  # a deictic or iconic draws among the 5 best of the units whose apex is nearest its target
CANDIDATE_UNITS = 20
START_WEIGHT = 0.3  # a candidate's score: apex error + this x distance of its (turned) start from the beat home
BEAT_PATH_M = (0.05, 0.35)
# Beats and signatures play where they were recorded or near it: their wrist stays in this box of the torso
# frame [m] (which keeps out the T-pose that opens a motion-capture recording).
GESTURE_SPACE_M = ((-0.35, -0.35, -0.15), (0.45, 0.7, 0.7))
SIGNATURE_PATH_M = 0.25
WAVE_S, WAVE_HZ, WAVE_RAD = 1.0, 2.2, 0.45
NOD_RAD, SHAKE_RAD, HEAD_HZ, HEAD_S = 0.2, 0.3, 2.5, 0.8
BOW_RAD, BOW_S = 0.22, 1.0
ELBOW_HANG = np.array([0.3, 1.0, -0.3]) / np.linalg.norm([0.3, 1.0, -0.3])  # a right elbow hangs down and out


def slerp(a: np.ndarray, b: np.ndarray, s: np.ndarray | float) -> np.ndarray:
    """Spherical interpolation of unit vectors a, b (..., 3) at s (broadcast; s > 1 extrapolates)."""
    s = np.asarray(s, float)
    cos = np.clip(np.sum(a * b, axis=-1, keepdims=True), -1.0, 1.0)
    theta = np.arccos(cos)
    sin = np.sin(theta)
    safe = sin > 1e-6
    wa = np.where(safe, np.sin((1 - s) * theta) / np.where(safe, sin, 1.0), 1 - s)
    wb = np.where(safe, np.sin(s * theta) / np.where(safe, sin, 1.0), s)
    out = wa * a + wb * b
    norm = np.linalg.norm(out, axis=-1, keepdims=True)
    return np.where(norm > 1e-9, out / np.maximum(norm, 1e-12), a)


def minimum_jerk(s: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile 10 s^3 - 15 s^4 + 6 s^5 of s in [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def rotations_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotations (N, 3, 3) taking unit vectors a (N, 3) onto b (N, 3); half a turn about an
    axis normal to a where b = -a."""
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis, axis=1)
    cos = np.clip(np.einsum("nk,nk->n", a, b), -1.0, 1.0)
    opposite = (sin < 1e-9) & (cos < 0)
    helper = np.eye(3)[np.argmin(np.abs(a), axis=1)]
    normal = np.cross(a, helper)
    unit = (
        np.where(opposite[:, None], normal, axis)
        / np.maximum(np.where(opposite, np.linalg.norm(normal, axis=1), sin), 1e-12)[:, None]
    )
    angle = np.where(opposite, np.pi, np.arctan2(sin, cos))
    return axis_rotations(unit, angle)


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) taking unit vector a onto unit vector b."""
    return rotations_between(a[None], b[None])[0]


def axis_rotations(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotations (T, 3, 3) by `angles` (T,) about the unit `axis` (3,) or per-frame axes (T, 3)."""
    axis = np.broadcast_to(axis, (len(angles), 3))
    cross = np.zeros((len(angles), 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    cross -= cross.transpose(0, 2, 1)
    sin, cos = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3) + sin * cross + (1 - cos) * cross @ cross


def two_link_arm(wrist_m: np.ndarray) -> np.ndarray:
    """Right-arm directions (2, 3) that put the wrist at `wrist_m` from the shoulder, elbow hanging."""
    distance = float(np.clip(np.linalg.norm(wrist_m), 0.05, UPPER_M + FORE_M - 1e-3))
    w = np.asarray(wrist_m, float) / np.linalg.norm(wrist_m)
    cos_shoulder = (UPPER_M**2 + distance**2 - FORE_M**2) / (2 * UPPER_M * distance)
    normal = ELBOW_HANG - (ELBOW_HANG @ w) * w
    normal /= np.linalg.norm(normal)
    upper = cos_shoulder * w + np.sqrt(max(0.0, 1 - cos_shoulder**2)) * normal
    fore = distance * w - UPPER_M * upper
    return np.stack([upper, fore / np.linalg.norm(fore)])


def time_scaled(unit: ArmUnit, tempo: float) -> tuple[np.ndarray, int]:
    """The unit's frames played `tempo` times as fast (linear in time, renormalised) and its apex frame."""
    n = len(unit.arm)
    m = max(2, round((n - 1) / tempo) + 1)
    position = np.linspace(0, n - 1, m)
    k = np.minimum(position.astype(int), n - 2)
    a = (position - k)[:, None, None]
    frames = (1 - a) * unit.arm[k] + a * unit.arm[k + 1]
    frames /= np.linalg.norm(frames, axis=-1, keepdims=True)
    return frames, round(unit.apex * (m - 1) / max(n - 1, 1))


def _unit_direction(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _turned(frames: np.ndarray, frame: int, target: np.ndarray) -> np.ndarray:
    """Arm frames turned rigidly about the shoulder so the wrist of `frame` points along `target`."""
    rotation = rotation_between(_unit_direction(wrist_offsets(frames[frame : frame + 1])[0]), _unit_direction(target))
    return frames @ rotation.T


def _wave(frames: np.ndarray, apex: int) -> np.ndarray:
    """A hold at the apex with the forearm swinging about the upper arm."""
    n = round(WAVE_S * POSE_FPS)
    t = np.arange(n) / POSE_FPS
    angles = WAVE_RAD * np.sin(2 * np.pi * WAVE_HZ * t)
    upper = frames[apex, 0]
    swings = axis_rotations(upper, angles) @ frames[apex, 1]
    hold = np.stack([np.broadcast_to(upper, (n, 3)), swings], axis=1)
    return np.concatenate([frames[: apex + 1], hold, frames[apex + 1 :]])


class Composer:
    """Turns transcripts into motion for one library of real units (see the module docstring)."""

    def __init__(self, library: MocapLibrary) -> None:
        self.library = library
        self.apexes = library.apex_offsets()
        paths = np.array([u.path_m for u in library.units])
        low, high = np.array(GESTURE_SPACE_M)
        inside = np.array(
            [bool(((w >= low) & (w <= high)).all()) for w in map(wrist_offsets, (u.arm for u in library.units))]
        )
        self.beats = np.flatnonzero(inside & (paths >= BEAT_PATH_M[0]) & (paths <= BEAT_PATH_M[1]))
        self.signatures = np.flatnonzero(inside & (paths >= SIGNATURE_PATH_M))
        if not len(self.beats) or not len(self.signatures):
            raise ValueError("the library has no beat-sized or signature-sized units")

    def base(self, frames: int, style: SpeakerStyle, rng: np.random.Generator) -> np.ndarray:
        """(frames, 9, 3) torso-frame directions: real rest clips end to end, each joined by a short blend."""
        rests = self.library.rests
        chunks: list[np.ndarray] = []
        total = 0
        while total < frames:
            clip = rests[int(rng.integers(len(rests)))]
            if chunks:
                blend = min(4, len(clip))
                s = minimum_jerk((np.arange(blend) + 1) / (blend + 1))[:, None, None]
                clip = clip.copy()
                clip[:blend] = slerp(chunks[-1][-1][None], clip[:blend], s)
            chunks.append(clip)
            total += len(clip)
        return np.concatenate(chunks)[:frames]

    def rest_arm(self, base: np.ndarray, style: SpeakerStyle, left: bool) -> np.ndarray:
        """(T, 2, 3) rest directions of one arm: the recorded arm, or the rest target with its micro-motion."""
        recorded = base[:, list(LEFT_ARM if left else RIGHT_ARM)]
        target = REST_TARGETS_M[style.rest_pose]
        if target is None:
            return recorded.copy()
        pose = two_link_arm(np.asarray(target))
        if left:
            pose = pose * MIRROR
        mean = recorded.mean(axis=0)
        mean /= np.linalg.norm(mean, axis=-1, keepdims=True)
        out = np.empty_like(recorded)
        for b in range(2):  # the clip's deviation from its mean, applied to the rest pose
            deviation = rotations_between(np.broadcast_to(mean[b], recorded[:, b].shape), recorded[:, b])
            out[:, b] = deviation @ pose[b]
        return out

    def stroke(self, plan: PlannedGesture, style: SpeakerStyle, rng: np.random.Generator) -> tuple[np.ndarray, int]:
        """Right-arm frames (n, 2, 3) of one arm gesture and the frame of its apex."""
        lexeme = plan.lexeme
        if lexeme is BEAT:
            if rng.random() < style.signature_rate:
                unit = self.library.units[int(self.signatures[style.signature_unit % len(self.signatures)])]
                return time_scaled(unit, style.tempo)
            unit = self.library.units[int(rng.choice(self.beats))]
            frames, apex = time_scaled(unit, style.tempo)
            frames = slerp(frames[:1], frames, style.amplitude)  # exaggerated about where it starts
            return _turned(frames, 0, np.asarray(style.beat_home_m)), apex
        target = np.asarray(lexeme.target_m, float)
        error = np.linalg.norm(self.apexes - target, axis=1)
        candidates = []
        for k in np.argsort(error)[:CANDIDATE_UNITS]:
            unit = self.library.units[int(k)]
            start = wrist_offsets(_turned(unit.arm, unit.apex, target)[:1])[0]
            candidates.append((error[k] + START_WEIGHT * np.linalg.norm(start - style.beat_home_m), int(k)))
        best = [k for _, k in sorted(candidates)[:NEAREST_UNITS]]
        frames, apex = time_scaled(self.library.units[int(rng.choice(best))], style.tempo)
        frames = _turned(frames, apex, target)
        return (_wave(frames, apex), apex) if lexeme.name == "wave" else (frames, apex)

    def arm_track(self, rest: np.ndarray, events: list[tuple[int, np.ndarray]], tempo: float) -> np.ndarray:
        """One arm's (T, 2, 3) motion: events (start frame, frames) over the rest track, joined smoothly."""
        track = rest.copy()
        frames_total = len(rest)
        tau = max(2, round(TRANSITION_S * POSE_FPS / tempo))
        rest_gap = round(REST_GAP_S * POSE_FPS)
        placed: list[tuple[int, int, np.ndarray]] = []
        for start, frames in sorted(events, key=lambda e: e[0]):
            start = max(start, 1)
            if (placed and start < placed[-1][1] + 2) or start >= frames_total - 1:
                continue
            end = min(start + len(frames), frames_total)
            track[start:end] = frames[: end - start]
            placed.append((start, end, frames[: end - start]))
        previous_end, previous_last = 0, None
        for start, end, frames in placed:
            gap = np.arange(previous_end, start)
            if previous_last is not None and start - previous_end <= rest_gap:  # hold, then move on
                s = minimum_jerk((gap - (start - min(tau, len(gap)) - 1)) / (min(tau, len(gap)) + 1))
                track[gap] = slerp(previous_last[None], np.broadcast_to(frames[0], (len(gap), 2, 3)), s[:, None, None])
            else:
                if previous_last is not None:  # retract
                    out = np.arange(previous_end, min(previous_end + tau, start))
                    s = minimum_jerk((out - previous_end + 1) / (tau + 1))
                    track[out] = slerp(previous_last[None], rest[out], s[:, None, None])
                into = np.arange(max(start - tau, previous_end), start)  # prepare
                s = minimum_jerk((into - (start - tau) + 1) / (tau + 1))
                track[into] = slerp(rest[into], np.broadcast_to(frames[0], (len(into), 2, 3)), s[:, None, None])
            previous_end, previous_last = end, frames[-1]
        if previous_last is not None:
            out = np.arange(previous_end, min(previous_end + tau, frames_total))
            s = minimum_jerk((out - previous_end + 1) / (tau + 1))
            track[out] = slerp(previous_last[None], rest[out], s[:, None, None])
        return track

    def compose(
        self, words: tuple[Word, ...], frames: int, style: SpeakerStyle, rng: np.random.Generator
    ) -> np.ndarray:
        """Directions (frames, 9, 3) of a speaker saying `words` (timed from frame 0)."""
        base = self.base(frames, style, rng)
        plans = plan_gestures(words, style.gesture_rate, style.right_handed, style.both_hands, rng)
        events: dict[str, list[tuple[int, np.ndarray]]] = {"left": [], "right": []}
        head = np.zeros((frames, 2))  # nod (about right), shake (about down) angles
        bow = np.zeros(frames)
        time = np.arange(frames) / POSE_FPS
        for plan in plans:
            name = plan.lexeme.name
            if name in ("nod", "shake", "bow"):
                window = (time >= plan.apex_s) & (time < plan.apex_s + HEAD_S)
                phase = (time[window] - plan.apex_s) / HEAD_S
                envelope = np.sin(np.pi * phase)
                if name == "bow":
                    bow[window] += BOW_RAD * np.sin(np.pi * np.clip((time[window] - plan.apex_s) / BOW_S, 0, 1))
                    head[window, 0] += NOD_RAD * envelope
                else:
                    amplitude = NOD_RAD if name == "nod" else SHAKE_RAD
                    head[window, 0 if name == "nod" else 1] += (
                        amplitude * envelope * np.sin(2 * np.pi * HEAD_HZ * (time[window] - plan.apex_s))
                    )
                continue
            frames_right, apex = self.stroke(plan, style, rng)
            start = round(plan.apex_s * POSE_FPS) - apex
            for arm in ("left", "right") if plan.arms == "both" else (plan.arms,):
                events[arm].append((start, frames_right * MIRROR if arm == "left" else frames_right))
        out = base.copy()
        for arm, bones in (("left", LEFT_ARM), ("right", RIGHT_ARM)):
            rest = self.rest_arm(base, style, arm == "left")
            out[:, list(bones)] = self.arm_track(rest, events[arm], style.tempo)
        right, down = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
        nods = axis_rotations(right, -head[:, 0]) @ axis_rotations(down, head[:, 1])
        out[:, 1:3] = np.einsum("tij,tbj->tbi", nods, out[:, 1:3])
        phases = rng.uniform(0, 2 * np.pi, 3)
        rates = rng.uniform(0.1, 0.3, 3)
        sway = style.sway_rad * np.sin(2 * np.pi * rates[:, None] * time[None] + phases[:, None])  # (3, T)
        body = (
            axis_rotations(right, -(sway[0] + bow))
            @ axis_rotations(np.array([0, 0, 1.0]), sway[1])
            @ axis_rotations(down, sway[2])
        )
        out = np.einsum("tij,tbj->tbi", body, out)
        return out / np.linalg.norm(out, axis=-1, keepdims=True)
