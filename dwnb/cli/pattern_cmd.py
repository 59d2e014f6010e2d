"""`dwnb pattern check|export|convert`: inspect, draw and convert sewing patterns."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dwnb.pattern import PatternError, load_pattern

GATHER_REPORT = 1.01  # seams whose sides differ by more than 1% are listed as gathers


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("pattern", help="check, export or convert a sewing pattern (GarmentCode or NeuralTailor JSON)")
    psub = p.add_subparsers(dest="pattern_command", metavar="ACTION")
    psub.required = True

    c = psub.add_parser("check", help="validate a pattern and print its panels, edges and seams")
    c.add_argument("spec", type=Path, help="pattern JSON file")
    c.set_defaults(func=check)

    e = psub.add_parser("export", help="draw a pattern true to scale as SVG, PNG, DXF or PDF")
    e.add_argument("spec", type=Path, help="pattern JSON file")
    e.add_argument("--svg", type=Path, metavar="FILE")
    e.add_argument("--png", type=Path, metavar="FILE")
    e.add_argument("--dxf", type=Path, metavar="FILE")
    e.add_argument("--pdf", type=Path, metavar="FILE", help="tiled printable pages")
    e.add_argument("--seam-allowance", type=float, default=None, metavar="CM")
    e.set_defaults(func=export)

    v = psub.add_parser("convert", help="rewrite a pattern as GarmentCode (cm) or NeuralTailor JSON")
    v.add_argument("spec", type=Path, help="pattern JSON file")
    v.add_argument("--to", choices=["garmentcode", "neuraltailor"], default="garmentcode")
    v.add_argument("--out", type=Path, required=True, metavar="FILE")
    v.add_argument("--tolerance", type=float, default=0.05, metavar="CM",
                   help="largest deviation allowed when NeuralTailor output turns cubic/circle edges into quadratic ones")
    v.set_defaults(func=convert)


def check(args: argparse.Namespace) -> int:
    try:
        pattern = load_pattern(args.spec, validate=False)
    except PatternError as exc:
        message = str(exc)
        print(message if message.startswith(str(args.spec)) else f"{args.spec}: {message}", file=sys.stderr)
        return 2
    problems = pattern.problems()
    if problems:
        for problem in problems:
            print(f"{args.spec}: {problem}", file=sys.stderr)
        print(f"{args.spec}: invalid ({len(problems)} problem{'s' if len(problems) > 1 else ''})", file=sys.stderr)
        return 2
    print(f"{args.spec}: valid {pattern.source_format} pattern '{pattern.name}'")
    print(f"  {len(pattern.panels)} panels, {sum(len(p.edges) for p in pattern.panels.values())} edges, "
          f"{len(pattern.stitches)} stitches, total seam length {pattern.total_seam_length():.1f} cm, "
          f"fabric area {pattern.area():.0f} cm^2")
    for name, panel in pattern.panels.items():
        kinds: dict[str, int] = {}
        for e in panel.edges:
            kinds[e.curve.kind] = kinds.get(e.curve.kind, 0) + 1
        kind_text = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))
        print(f"  panel {name!r}: {len(panel.edges)} edges ({kind_text}), area {panel.area():.0f} cm^2, "
              f"{'counter-clockwise' if panel.is_counter_clockwise else 'clockwise'}")
    gathers = [r for r in pattern.seams() if r.ratio > GATHER_REPORT]
    for r in gathers:
        s = r.stitch
        print(f"  gather: {s.a.panel}:{s.a.edge} ({r.length_a:.1f} cm) to {s.b.panel}:{s.b.edge} "
              f"({r.length_b:.1f} cm), ratio {r.ratio:.3f}")
    return 0


def export(args: argparse.Namespace) -> int:
    from dwnb.pattern.exports import export_pattern

    targets = [p for p in (args.svg, args.png, args.dxf, args.pdf) if p is not None]
    if not targets:
        raise ValueError("nothing to export: give at least one of --svg, --png, --dxf, --pdf")
    pattern = load_pattern(args.spec)
    for path in targets:
        export_pattern(pattern, path, seam_allowance=args.seam_allowance)
        print(f"wrote {path}")
    return 0


def convert(args: argparse.Namespace) -> int:
    pattern = load_pattern(args.spec)
    pattern.save(args.out, format=args.to, tolerance=args.tolerance)
    print(f"wrote {args.out} ({args.to})")
    return 0
