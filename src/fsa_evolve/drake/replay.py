"""3-D replays of Drake trials: every recorded skill simulation of a trial as one animation in
Drake's Meshcat, saved as a self-contained HTML file (Meshcat's static HTML, its viewer
inlined) that a browser opens from the file system, with a time slider.

A recorded simulation leaves a clip beside its PNG strip (``stepNN_skill.clip.npz``): every
illustration geometry of the scene (the PR2's links, the table, the floor, the objects), its
shape and colour, and its pose in the world at ``FPS`` frames per second. ``write_replay``
plays a trial's clips one after the other, each scene shown only while its clip plays (each
skill's simulation is a scene of its own, the robot at its origin).

Meshcat runs a small web server on localhost while the file is made; Drake refuses it when
``DRAKE_ALLOW_NETWORK`` is set and does not name ``meshcat`` (``meshcat_allowed`` tells).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from fsa_evolve.atomic import write_atomic

from pydrake.geometry import Box, Capsule, Cylinder, Meshcat, MeshcatAnimation, MeshcatParams, Rgba, Role, \
    Sphere  # noqa: E402
from pydrake.math import RigidTransform  # noqa: E402

FPS = 25
CLIP_SUFFIX = ".clip.npz"


def meshcat_allowed() -> bool:
    """Whether Drake may start Meshcat here (``DRAKE_ALLOW_NETWORK`` unset, or naming meshcat)."""
    value = os.environ.get("DRAKE_ALLOW_NETWORK")
    return value is None or "meshcat" in value.split(":")


def _shape_spec(shape: Any) -> list[Any]:
    if isinstance(shape, Box):
        return ["box", shape.width(), shape.depth(), shape.height()]
    if isinstance(shape, Cylinder):
        return ["cylinder", shape.radius(), shape.length()]
    if isinstance(shape, Sphere):
        return ["sphere", shape.radius()]
    if isinstance(shape, Capsule):
        return ["capsule", shape.radius(), shape.length()]
    raise ValueError(f"a replay draws boxes, cylinders, spheres and capsules, not {type(shape).__name__}")


def _shape(spec: Sequence[Any]) -> Any:
    kind, *size = spec
    return {"box": Box, "cylinder": Cylinder, "sphere": Sphere, "capsule": Capsule}[kind](*size)


def scene_geometry(plant: Any, plant_context: Any) -> tuple[list[Any], list[Any], list[str]]:
    """(geometry ids, shape specs, colours as JSON lists) of the scene's illustration geometry."""
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    inspector = query.inspector()
    ids = list(inspector.GetAllGeometryIds(Role.kIllustration))
    specs, colours = [], []
    for gid in ids:
        specs.append(_shape_spec(inspector.GetShape(gid)))
        props = inspector.GetIllustrationProperties(gid)
        rgba = props.GetPropertyOrDefault("phong", "diffuse", Rgba(0.7, 0.7, 0.7, 1.0))
        colours.append([rgba.r(), rgba.g(), rgba.b(), rgba.a()])
    return ids, specs, colours


def geometry_poses(plant: Any, plant_context: Any, ids: Sequence[Any]) -> np.ndarray:
    """Each geometry's pose in the world now, as 4 x 4 matrices."""
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    return np.array([query.GetPoseInWorld(gid).GetAsMatrix4() for gid in ids])


def save_clip(path: str | Path, title: str, specs: list[Any], colours: list[Any], times: np.ndarray,
              poses: np.ndarray) -> Path:
    """``poses``: frames x geometries x 4 x 4."""
    import io

    path = Path(path)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, title=title, shapes=json.dumps({"specs": specs, "colours": colours}),
                        times=np.asarray(times, dtype=float), poses=np.asarray(poses, dtype=np.float32))
    write_atomic(path, buffer.getvalue())
    return path


def clips_in(folder: str | Path) -> list[Path]:
    """A trial's clips, in the order its skills ran."""
    return sorted(Path(folder).glob("step*" + CLIP_SUFFIX),  # a skill's clips: stepNN_skill, then _part2 ...
                  key=lambda p: (int(re.match(r"step(\d+)", p.name).group(1)), p.name))  # type: ignore[union-attr]


def write_replay(clips: Sequence[str | Path], out: str | Path, *, title: str = "") -> Path:
    """One self-contained HTML replay of ``clips``, played in order."""
    if not meshcat_allowed():
        raise RuntimeError("Meshcat is refused by DRAKE_ALLOW_NETWORK; allow it with DRAKE_ALLOW_NETWORK=meshcat")
    params = MeshcatParams()
    params.host = "localhost"
    meshcat = Meshcat(params)
    try:
        animation = MeshcatAnimation(FPS)
        animation.set_repetitions(1)
        start = 0
        loaded = []
        for clip in clips:
            with np.load(clip) as data:
                shapes = json.loads(str(data["shapes"]))
                loaded.append((str(data["title"]), shapes, data["poses"].astype(float)))
        for i, (clip_title, shapes, poses) in enumerate(loaded):
            frames = len(poses)
            root = f"/replay/{i:02d}"
            for g, (spec, colour) in enumerate(zip(shapes["specs"], shapes["colours"])):
                meshcat.SetObject(f"{root}/{g}", _shape(spec), Rgba(*colour))
                for f in range(frames):
                    animation.SetTransform(start + f, f"{root}/{g}", RigidTransform(poses[f, g]))
            meshcat.SetProperty(root, "visible", i == 0)
            if start > 0:
                animation.SetProperty(0, root, "visible", False)
                animation.SetProperty(start - 1, root, "visible", False)
            animation.SetProperty(start, root, "visible", True)
            end = start + frames - 1
            if i + 1 < len(loaded):
                animation.SetProperty(end + 1, root, "visible", False)
            start = end + 1
        meshcat.SetCameraPose([-0.5, -1.3, 1.45], [0.6, 0.0, 0.7])
        meshcat.SetAnimation(animation)
        html = meshcat.StaticHtml()
    finally:
        del meshcat
    if title:
        html = html.replace("<title>Drake MeshCat</title>", f"<title>{_escape(title)}</title>", 1)
    out = Path(out)
    write_atomic(out, html)
    return out


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
