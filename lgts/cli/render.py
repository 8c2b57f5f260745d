"""``lgts render``: draw an environment's first state to a PNG file."""

from __future__ import annotations

import argparse
import io
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    import numpy as np

#: The largest grid (``--size``; lgts.rl.validate.MAX_SIZE), tile (``--tile-size``) and
#: image side in pixels (size times tile).
MAX_SIZE = 64
MAX_TILE = 64
MAX_PIXELS = 4096


def register(sub: Any) -> None:
    """Add the ``render`` sub-command to the ``lgts`` parser."""
    p = sub.add_parser(
        "render",
        help="render an environment's layout to a PNG",
        description=(
            "Reset ENV_ID (an LgTS domain such as LgTS-DoorKey-v0, or any registered "
            "Gymnasium id with an rgb_array renderer) with the given seed and write the "
            "rendered first state as a PNG."
        ),
    )
    p.add_argument("env_id", metavar="ENV_ID", help="a Gymnasium id, e.g. LgTS-DoorKey-v0")
    from lgts.cli._common import int_option, seed_option

    p.add_argument("--size", type=int_option(1, MAX_SIZE), default=None, metavar="N",
                   help="grid size, walls included (the domain's default when left out)")
    p.add_argument("--seed", type=seed_option(), default=0, metavar="S", help="reset seed")
    p.add_argument("--tile-size", type=int_option(1, MAX_TILE), default=32, metavar="PX",
                   help="pixels per cell")
    p.add_argument("-o", "--output", required=True, metavar="FILE.png",
                   help="where to write the PNG ('-' for standard output)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import gymnasium

    import lgts.envs
    from lgts.cli._common import refuse_wrong_suffix, write_output
    from lgts.errors import InputError, UnknownNameError

    refuse_wrong_suffix(args.output, "PNG", (".png",))
    if args.env_id not in gymnasium.registry:
        import minigrid  # noqa: F401  (registers the MiniGrid-* ids)

        if args.env_id not in gymnasium.registry:
            raise UnknownNameError("environment", args.env_id, lgts.envs.ENV_IDS)
    side = (args.size or 10) * args.tile_size
    if side > MAX_PIXELS:
        raise InputError(f"--size {args.size or 10} with --tile-size {args.tile_size} draws "
                         f"{side} px a side, more than {MAX_PIXELS}; use a smaller tile")
    kwargs: dict[str, Any] = {"render_mode": "rgb_array"}
    if args.size is not None:
        kwargs["size"] = args.size
    if args.env_id in lgts.envs.ENV_IDS or args.env_id.startswith("MiniGrid-"):
        kwargs["tile_size"] = args.tile_size
    try:
        env = gymnasium.make(args.env_id, **kwargs)
        try:
            env.reset(seed=args.seed)
            image = env.render()
        finally:
            env.close()
    except (gymnasium.error.Error, TypeError, ValueError) as err:
        if isinstance(err, InputError):
            raise
        raise InputError(f"{args.env_id}: cannot render it: {type(err).__name__}: "
                         f"{str(err).splitlines()[0] if str(err) else ''}") from None
    if getattr(image, "ndim", 0) != 3:
        raise InputError(f"{args.env_id}: its renderer gave no RGB image")
    data = encode_png(image)
    write_output(data, args.output)
    if args.output != "-":
        height, width = cast("np.ndarray", image).shape[:2]
        print(f"wrote {args.output} ({width}x{height} px)")
    return 0


def encode_png(image: Any) -> bytes:
    """Encode an ``(H, W, 3)`` uint8 array as PNG bytes (with PIL, else matplotlib)."""
    buffer = io.BytesIO()
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - PIL comes with matplotlib
        from matplotlib import image as mpimg

        mpimg.imsave(buffer, image, format="png")
    else:
        Image.fromarray(image).save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()
