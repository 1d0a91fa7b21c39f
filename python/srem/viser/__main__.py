"""``python -m srem.viser``: serve a scene in viser on loopback until Ctrl-C."""

import argparse

import srem

from ._viewer import Viewer


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m srem.viser", description=__doc__)
    parser.add_argument("--scene", required=True, help="the scene file (*.scene.json)")
    parser.add_argument("--library", help="a library folder (default: scenes/concepts, else the shipped library)")
    parser.add_argument("--instruction", default=Viewer.DEFAULT_INSTRUCTION, help="the instruction box's first text")
    parser.add_argument("--host", default="127.0.0.1", help="the address to serve on (default: loopback)")
    parser.add_argument("--port", type=int, default=8080)
    args = parser.parse_args()
    library = srem.Library.load(args.library) if args.library else srem.Library.default()
    viewer = Viewer(
        srem.Scene.load(args.scene),
        library=library,
        host=args.host,
        port=args.port,
        instruction=args.instruction,
    )
    print(f"srem.viser: http://{args.host}:{viewer.port} (Ctrl-C stops)", flush=True)
    try:
        viewer.server.sleep_forever()
    except KeyboardInterrupt:
        viewer.stop()


if __name__ == "__main__":
    main()
