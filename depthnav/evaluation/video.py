"""An animation of one episode: the policy's depth input beside the top-down view (GIF or MP4)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..sim.worlds import MAP_RES_M

PIXELS_PER_CELL = 2  # map pixels per 5 cm


class EpisodeRecorder:
    """Pass `recorder.on_step` to evaluate(); call save() after the first episode."""

    def __init__(self, max_frames: int = 300):  # 30 s of 10 Hz; each composed frame is ~1.4 MB in memory
        self.frames: list[np.ndarray] = []
        self.path: list[tuple[float, float]] = []
        self.max_frames = max_frames
        self.done = False

    def on_step(self, env, obs: np.ndarray, info: dict) -> None:
        if self.done:
            return
        self.path.append(info["pose"][:2])
        if len(self.frames) < self.max_frames:
            self.frames.append(self._frame(env, obs, info))
        if info["collision"] or info["goal_reached"] or info["stopped"] or info["steps"] >= env.task.max_episode_steps:
            self.done = True

    def _frame(self, env, obs: np.ndarray, info: dict) -> np.ndarray:
        lo, hi = env.pipeline.bounds
        depth = np.clip((obs[0] - lo) / (hi - lo) * 255, 0, 255).astype(np.uint8)
        occ = env.world.occupancy[::-1]  # image rows run north to south
        top = cv2.cvtColor(((1 - occ) * 200 + 30).astype(np.uint8), cv2.COLOR_GRAY2BGR)
        top = cv2.resize(top, None, fx=PIXELS_PER_CELL, fy=PIXELS_PER_CELL, interpolation=cv2.INTER_NEAREST)
        h = top.shape[0]
        pts = np.array([[x / MAP_RES_M * PIXELS_PER_CELL, h - y / MAP_RES_M * PIXELS_PER_CELL] for x, y in self.path],
                       np.int32)
        cv2.polylines(top, [pts], False, (255, 140, 0), 1)
        x, y, yaw = info["pose"]
        c = (int(x / MAP_RES_M * PIXELS_PER_CELL), int(h - y / MAP_RES_M * PIXELS_PER_CELL))
        tip = (int(c[0] + 12 * np.cos(yaw)), int(c[1] - 12 * np.sin(yaw)))
        cv2.circle(top, c, 4, (0, 0, 255), -1)
        cv2.line(top, c, tip, (0, 0, 255), 2)
        scale = top.shape[0] / depth.shape[0]
        left = cv2.resize(depth, (int(depth.shape[1] * scale), top.shape[0]), interpolation=cv2.INTER_NEAREST)
        left = cv2.cvtColor(left, cv2.COLOR_GRAY2BGR)
        frame = np.hstack([left, top])
        cv2.putText(frame, f"t={info['steps'] / 10:.1f}s", (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 200, 255), 2)
        return frame

    def save(self, out: Path) -> None:
        if not self.frames:
            return
        if out.suffix.lower() == ".gif":
            from PIL import Image

            images = [Image.fromarray(cv2.cvtColor(f, cv2.COLOR_BGR2RGB)).resize((f.shape[1] // 2, f.shape[0] // 2))
                      for f in self.frames[::2]]
            images[0].save(out, save_all=True, append_images=images[1:], duration=200, loop=0)
            return
        h, w = self.frames[0].shape[:2]
        writer = cv2.VideoWriter(str(out), cv2.VideoWriter_fourcc(*"mp4v"), 10, (w, h))
        for f in self.frames:
            writer.write(f)
        writer.release()
