#!/usr/bin/env python3
"""Write docs/assets/pictures/: the pictures the documentation shows, drawn by the tool itself.

Runs ``python -m graspcli analyze SPEC... --render`` on the shipped specs the pages use, into a
temporary folder, and keeps a reduced copy of each picture a page names: half the width
(600 px), 128-colour palette, so that the committed site stays small. The pictures are the
tool's own output, only resampled; run the script again after a change to what the pictures
draw.

Usage: python scripts/make_docs_pictures.py [OUT]   (default docs/assets/pictures)
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: spec (relative to the repository) -> the pictures of its report the pages show.
PICTURES: dict[str, tuple[str, ...]] = {
    "specs/mls-soft-box.yaml": ("grasp",),
    "specs/three-finger-cylinder.yaml": ("grasp",),
    "specs/quadruped-stand.yaml": ("legged",),
    "specs/eight-cable-crossed.yaml": ("cable", "workspace"),
    "specs/sampling/mug-antipodal.yaml": ("grasp", "grasps", "quality"),
    "specs/sampling/mug-parallel-jaw.yaml": ("grasp",),
    "specs/sampling/ellipsoid-synthesis.yaml": ("grasp",),
}
#: Width of the copies [px] (the tool draws 1200 px wide) and their palette size.
WIDTH = 600
COLOURS = 128


def reduce(src: Path, dst: Path) -> None:
    """Write a WIDTH-wide, COLOURS-colour copy of the PNG ``src`` to ``dst`` (no metadata)."""
    from PIL import Image

    with Image.open(src) as im:
        im = im.convert("RGB")
        h = round(im.height * WIDTH / im.width)
        small = im.resize((WIDTH, h), Image.Resampling.LANCZOS)
        small.quantize(colors=COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
            dst, format="PNG", optimize=True)


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else ROOT / "docs" / "assets" / "pictures"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "graspcli", "analyze", *PICTURES, "-o", tmp, "-q", "--render"]
        subprocess.run(cmd, cwd=ROOT, check=True)
        for spec, kinds in PICTURES.items():
            stem = Path(spec).stem
            for kind in kinds:
                name = f"{stem}.{kind}.png"
                reduce(Path(tmp) / name, out / name)
                print(f"{out / name}: {(out / name).stat().st_size} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
