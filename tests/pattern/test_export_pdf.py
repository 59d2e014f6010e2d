"""The tiled 1:1 PDF (written through matplotlib), read back with a small PDF
reader of its own: the xref table, the page tree, the content streams
(decompressed) and a graphics-state walk that puts every stroked path, text and
image in page points. The drawing is checked against the pattern's own
geometry (Panel.sample_edge), the fabric images against the PanelImages they
came from, and, where poppler's pdftoppm is installed, a rasterised page."""
from __future__ import annotations

import re
import shutil
import subprocess
import threading
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from dwnb.pattern import Edge, Panel, PanelImage, Pattern, export_pattern, layout_pattern, load_pattern, save_pdf
from dwnb.pattern.export_pdf import PAPER_SIZES, PT_PER_CM, layout_to_pdf, tile_grid
from dwnb.pattern.flatten import flatten_outline, panel_bounds
from dwnb.pattern.marks import LINE_WIDTH

ROOT = Path(__file__).resolve().parents[2]
PATTERNS = ROOT / "dwnb/data/patterns"
HOODY = PATTERNS / "garmentcode/hoody_mean_specification.json"
TEE = PATTERNS / "neuraltailor/basic_tee/tee_sleeveless.json"


# --------------------------------------------------------------------------- a small PDF reader
@dataclass(frozen=True)
class Ref:
    number: int


class Name(str):
    pass


@dataclass
class Stream:
    info: dict
    raw: bytes

    def data(self) -> bytes:
        f = self.info.get("Filter")
        if f is None:
            return self.raw
        assert f in ("FlateDecode", ["FlateDecode"]), f
        return zlib.decompress(self.raw)


_DELIM = b"()<>[]{}/%"
_WS = b" \t\r\n\f\x00"


class _Lexer:
    """PDF tokens: numbers, names, strings, brackets, dict markers, keywords."""

    def __init__(self, data: bytes, pos: int = 0):
        self.data, self.pos = data, pos

    def _skip(self):
        d = self.data
        while self.pos < len(d):
            if d[self.pos] in _WS:
                self.pos += 1
            elif d[self.pos:self.pos + 1] == b"%":
                while self.pos < len(d) and d[self.pos] not in b"\r\n":
                    self.pos += 1
            else:
                break

    def token(self):
        self._skip()
        d, p = self.data, self.pos
        if p >= len(d):
            return None
        two = d[p:p + 2]
        if two in (b"<<", b">>"):
            self.pos += 2
            return two.decode()
        ch = d[p:p + 1]
        if ch in b"[]":
            self.pos += 1
            return ch.decode()
        if ch == b"(":
            return self._string()
        if ch == b"<":
            end = d.index(b">", p)
            self.pos = end + 1
            return bytes.fromhex(d[p + 1:end].decode())
        if ch == b"/":
            q = p + 1
            while q < len(d) and d[q] not in _WS and d[q] not in _DELIM:
                q += 1
            self.pos = q
            return Name(d[p + 1:q].decode("latin-1"))
        q = p
        while q < len(d) and d[q] not in _WS and d[q] not in _DELIM:
            q += 1
        self.pos = q
        word = d[p:q].decode("latin-1")
        if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)", word):
            return float(word) if "." in word else int(word)
        return ("op", word)

    def _string(self) -> bytes:
        d, p, depth, out = self.data, self.pos + 1, 1, bytearray()
        escapes = {ord("n"): b"\n", ord("r"): b"\r", ord("t"): b"\t", ord("b"): b"\b", ord("f"): b"\f"}
        while True:
            c = d[p]
            if c == ord("\\"):
                nxt = d[p + 1]
                if nxt in escapes:
                    out += escapes[nxt]
                    p += 2
                elif chr(nxt) in "01234567":
                    m = re.match(rb"[0-7]{1,3}", d[p + 1:p + 4])
                    out.append(int(m.group(), 8) & 255)
                    p += 1 + len(m.group())
                else:
                    out.append(nxt)
                    p += 2
                continue
            if c == ord("("):
                depth += 1
            elif c == ord(")"):
                depth -= 1
                if depth == 0:
                    self.pos = p + 1
                    return bytes(out)
            out.append(c)
            p += 1

    def value(self, tok=None):
        """One object; ``N G R`` references come back as Ref."""
        tok = self.token() if tok is None else tok
        if tok == "<<":
            items = self._until(">>")
            return {items[k]: items[k + 1] for k in range(0, len(items), 2)}
        if tok == "[":
            return self._until("]")
        return tok

    def _until(self, closer: str) -> list:
        items: list = []
        while True:
            tok = self.token()
            if tok == closer:
                return items
            if tok == ("op", "R"):
                gen, num = items.pop(), items.pop()
                items.append(Ref(num))
                continue
            items.append(self.value(tok))


@dataclass
class Page:
    media_box: list
    stroked: list = field(default_factory=list)   # (points (n, 2) pt, line width pt, stroke rgb)
    texts: list = field(default_factory=list)     # the strings of each text-showing operator
    images: list = field(default_factory=list)    # (image dict, ctm (3, 3)) for each image drawn


class Pdf:
    def __init__(self, data: bytes):
        self.data = data
        start = int(re.search(rb"startxref\s+(\d+)\s+%%EOF\s*$", data).group(1))
        assert data.startswith(b"xref", start), "startxref does not point at the xref table"
        lex = _Lexer(data, start + 4)
        first, count = lex.token(), lex.token()
        assert first == 0
        self.offsets = {}
        for k in range(count):
            off, _gen, kind = lex.token(), lex.token(), lex.token()
            if kind == ("op", "n"):
                self.offsets[k] = off
        assert lex.token() == ("op", "trailer")
        self.trailer = lex.value()
        self._cache: dict[int, object] = {}

    def obj(self, number: int):
        if number not in self._cache:
            lex = _Lexer(self.data, self.offsets[number])
            assert (lex.token(), lex.token(), lex.token()) == (number, 0, ("op", "obj")), f"object {number}"
            value = lex.value()
            after = _Lexer(self.data, lex.pos)
            if after.token() == ("op", "stream"):
                p = after.pos + (2 if self.data[after.pos:after.pos + 2] == b"\r\n" else 1)
                value = Stream(value, self.data[p:p + self.resolve(value["Length"])])
            self._cache[number] = value
        return self._cache[number]

    def resolve(self, v):
        while isinstance(v, Ref):
            v = self.obj(v.number)
        return v

    def pages(self) -> list[Page]:
        root = self.resolve(self.resolve(self.trailer["Root"])["Pages"])
        out = []
        for kid in root["Kids"]:
            page = self.resolve(kid)
            assert page["Type"] == "Page"
            contents = self.resolve(page["Contents"])
            parts = contents if isinstance(contents, list) else [contents]
            content = b"\n".join(self.resolve(c).data() for c in parts)
            xobjects = self.resolve(self.resolve(page["Resources"]).get("XObject", {}))
            out.append(_run(content, [float(v) for v in page["MediaBox"]],
                            {k: self.resolve(v) for k, v in xobjects.items()}))
        return out


def _bezier(p0, p1, p2, p3, n=24) -> np.ndarray:
    t = np.linspace(0, 1, n + 1)[1:, None]
    return (1 - t) ** 3 * p0 + 3 * t * (1 - t) ** 2 * p1 + 3 * t ** 2 * (1 - t) * p2 + t ** 3 * p3


def _run(content: bytes, media_box: list, xobjects: dict) -> Page:
    """Walk a content stream: the CTM (q, Q, cm), the stroke state (w, RG, G),
    paths (m, l, c, re, h) flattened in page points, text strings, images."""
    page = Page(media_box)
    lex = _Lexer(content)
    ctm, width, colour = np.eye(3), 1.0, (0.0, 0.0, 0.0)
    stack, args, subpaths = [], [], []

    def at(x, y):
        return (np.array([x, y, 1.0]) @ ctm)[:2]

    while (tok := lex.token()) is not None:
        if tok in ("[", "<<"):
            args.append(lex.value(tok))
            continue
        if not (isinstance(tok, tuple) and tok[0] == "op"):
            args.append(tok)
            continue
        op = tok[1]
        if op == "q":
            stack.append((ctm, width, colour))
        elif op == "Q":
            ctm, width, colour = stack.pop()
        elif op == "cm":
            a, b, c, d, e, f = args
            ctm = np.array([[a, b, 0], [c, d, 0], [e, f, 1]], dtype=float) @ ctm
        elif op == "w":
            width = float(args[0]) * float(np.sqrt(abs(np.linalg.det(ctm[:2, :2]))))
        elif op == "RG":
            colour = tuple(float(v) for v in args)
        elif op == "G":
            colour = (float(args[0]),) * 3
        elif op == "m":
            subpaths.append([at(*args)])
        elif op == "l":
            subpaths[-1].append(at(*args))
        elif op == "c":
            ctrl = [at(args[k], args[k + 1]) for k in (0, 2, 4)]
            subpaths[-1] += list(_bezier(subpaths[-1][-1], *ctrl))
        elif op == "re":
            x, y, w, h = args
            subpaths.append([at(x, y), at(x + w, y), at(x + w, y + h), at(x, y + h), at(x, y)])
        elif op == "h":
            if subpaths:
                subpaths[-1].append(subpaths[-1][0])
        elif op in ("S", "s", "B", "B*", "b", "b*"):
            page.stroked += [(np.array(sp), width, colour) for sp in subpaths]
            subpaths = []
        elif op in ("f", "F", "f*", "n"):
            subpaths = []
        elif op == "Tj":
            page.texts.append(args[0].decode("cp1252"))
        elif op == "TJ":
            page.texts.append("".join(s.decode("cp1252") for s in args[0] if isinstance(s, bytes)))
        elif op == "Do":
            xobject = xobjects[args[0]]
            if isinstance(xobject, Stream) and xobject.info.get("Subtype") == "Image":
                page.images.append((xobject.info, ctm.copy()))
        args = []
    return page


def read_pdf(data: bytes) -> list[Page]:
    assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    return Pdf(data).pages()


# --------------------------------------------------------------------------- helpers
def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of the (m, 2) points to the nearest of the segments a[k]-b[k] (brute force)."""
    d = b - a
    t = np.clip(((points[:, None] - a[None]) * d[None]).sum(-1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
    return np.linalg.norm(points[:, None] - (a[None] + t[..., None] * d[None]), axis=-1).min(1)


def tile_view(layout, r: int, c: int, paper: str = "A4", margin: float = 1.0, overlap: float = 1.0) -> np.ndarray:
    """(2, 2) sheet cm that tile (r, c) shows, by the documented tiling (an oracle apart from export_pdf)."""
    area = np.array(PAPER_SIZES[paper]) - 2 * margin
    x0 = c * (area[0] - overlap)
    y1 = layout.height - r * (area[1] - overlap)
    return np.array([[x0, y1 - area[1]], [x0 + area[0], y1]])


def page_to_sheet(points_pt: np.ndarray, view: np.ndarray, margin: float = 1.0) -> np.ndarray:
    return points_pt / PT_PER_CM - margin + view[0]


def fabric(panel: Panel, texels_per_cm: float, rng=None, colour=None) -> PanelImage:
    """A PanelImage over the panel's box, alpha 255 at the texels whose centre is
    inside the outline; random RGB, or ``colour(x, y)`` (cm) -> (k, 3) uint8."""
    from matplotlib.path import Path as MplPath

    b = panel_bounds(panel)
    w, h = np.ceil((b[1] - b[0]) * texels_per_cm - 1e-9).astype(int)
    xs = b[0, 0] + (np.arange(w) + 0.5) / texels_per_cm
    ys = b[0, 1] + h / texels_per_cm - (np.arange(h) + 0.5) / texels_per_cm
    xy = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    rgba = np.zeros((h * w, 4), dtype=np.uint8)
    rgba[:, :3] = colour(xy[:, 0], xy[:, 1]) if colour else (rng or np.random.default_rng(0)).integers(0, 256, (h * w, 3))
    rgba[:, 3] = np.where(MplPath(flatten_outline(panel, 0.01)).contains_points(xy), 255, 0)
    return PanelImage(rgba.reshape(h, w, 4), b[0], texels_per_cm)


def square_pattern(side: float) -> Pattern:
    v = [[0, 0], [side, 0], [side, side], [0, side]]
    return Pattern(panels={"square": Panel("square", v, [Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)])},
                   name="square")


def checkerboard(x, y) -> np.ndarray:
    """Red and blue 1 cm squares, red where floor(x) + floor(y) is even."""
    red = (np.floor(x).astype(int) + np.floor(y).astype(int)) % 2 == 0
    return np.where(red[:, None], [[220, 30, 30]], [[30, 30, 220]]).astype(np.uint8)


# --------------------------------------------------------------------------- tiling and scale
@pytest.mark.parametrize("paper", ["A4", "Letter"])
def test_pdf_tiles_at_one_to_one(paper, tmp_path):
    pattern = load_pattern(HOODY)
    layout = layout_pattern(pattern, seam_allowance=1.0)
    pages = read_pdf(save_pdf(pattern, tmp_path / "p.pdf", seam_allowance=1.0, paper=paper).read_bytes())
    rows, cols = tile_grid(layout, paper)
    assert len(pages) == 1 + rows * cols and rows * cols > 1
    w, h = (v * PT_PER_CM for v in PAPER_SIZES[paper])
    for page in pages:
        assert page.media_box == pytest.approx([0, 0, w, h], abs=1e-3)
    cover = " ".join(pages[0].texts)
    assert "5 cm" in cover and "Print at 100%" in cover and "A1" in cover
    # the calibration square: a stroked closed path 5 cm a side
    squares = [pts for pts, _, _ in pages[0].stroked
               if len(pts) <= 6 and np.allclose(pts[0], pts[-1]) and np.ptp(pts, axis=0) == pytest.approx([5 * PT_PER_CM] * 2, abs=1e-3)]
    assert len(squares) == 1
    texts = [" ".join(p.texts) for p in pages[1:]]
    assert f"page A1 (row 1 of {rows}, column 1 of {cols})" in texts[0]
    assert f"row {rows} of {rows}" in texts[-1] and "right: A2" in texts[0] and "below: B1" in texts[0]
    for name in pattern.panels:
        assert any(name in t for t in [cover] + texts), name
    # every outline stroke on every tile, mapped back through the tiling, lies on a true edge
    edges = [placed.to_sheet(placed.panel.sample_edge(i, 400)) for placed in layout.panels.values()
             for i in range(len(placed.panel.edges))]
    a, b = np.vstack([e[:-1] for e in edges]), np.vstack([e[1:] for e in edges])  # the true edges' segments
    seen = 0
    for k, page in enumerate(pages[1:]):
        view = tile_view(layout, k // cols, k % cols, paper)
        outline = [pts for pts, lw, rgb in page.stroked if lw == pytest.approx(LINE_WIDTH * PT_PER_CM, rel=1e-3)
                   and rgb == (0, 0, 0)]
        for pts in outline:
            sheet = page_to_sheet(pts, view)
            nearest = segment_distance(sheet[::5], a, b)
            assert nearest.max() < 0.002, f"page {k + 2}: an outline is {nearest.max():.4f} cm off the pattern"
            seen += len(pts)
    assert seen > 1000


def test_untextured_pdf_pages_and_sizes_are_unchanged(tmp_path):
    """No textures, or an empty mapping: the same pages (tile_grid's count, the
    paper's size) and no image at all; the file is the same bytes each time."""
    pattern = load_pattern(TEE)
    layout = layout_pattern(pattern)
    data = layout_to_pdf(layout)
    assert layout_to_pdf(layout, textures={}) == data
    pages = read_pdf(data)
    rows, cols = tile_grid(layout)
    assert len(pages) == 1 + rows * cols
    assert all(p.media_box == pytest.approx([0, 0, 21 * PT_PER_CM, 29.7 * PT_PER_CM], abs=1e-3) for p in pages)
    assert not any(p.images for p in pages)


def test_pdf_writers_in_two_threads_write_what_one_writes():
    layout = layout_pattern(load_pattern(TEE))
    alone = layout_to_pdf(layout)
    out: list[bytes] = [b"", b""]

    def write(k):
        out[k] = layout_to_pdf(layout, paper="A4" if k == 0 else "Letter")

    threads = [threading.Thread(target=write, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out[0] == alone
    assert len(read_pdf(out[1])) == 1 + np.prod(tile_grid(layout, "Letter"))


# --------------------------------------------------------------------------- fabric
def test_textured_pdf_embeds_an_image_on_every_tile_a_textured_panel_touches():
    pattern = load_pattern(TEE)
    layout = layout_pattern(pattern, seam_allowance=1.0)
    textured = list(pattern.panels)[:1]
    tex = {name: fabric(pattern.panels[name], 4.0) for name in textured}
    plain = read_pdf(layout_to_pdf(layout))
    pages = read_pdf(layout_to_pdf(layout, textures=tex))
    assert len(pages) == len(plain) and [p.media_box for p in pages] == [p.media_box for p in plain]
    assert not pages[0].images  # the map is drawn without the fabric
    rows, cols = tile_grid(layout)
    placed = layout.panels[textured[0]]
    cut = np.stack([placed.allowance.min(0), placed.allowance.max(0)])  # what the fabric is clipped to
    touched = 0
    for k, page in enumerate(pages[1:]):
        view = tile_view(layout, k // cols, k % cols)
        meet = np.minimum(cut[1], view[1]) - np.maximum(cut[0], view[0])
        if (meet > 0.5).all():
            touched += 1
            assert page.images, f"tile {k}: the textured panel is on it but no image is"
        elif (meet < -0.5).any():
            assert not page.images, f"tile {k}: an image on a tile the panel does not reach"
        for info, ctm in page.images:
            assert info["Filter"] == "FlateDecode"
            # the image is drawn texel for texel at 1:1: Width texels span Width / 4 cm, unsampled
            size_cm = np.abs(np.diag(ctm[:2, :2])) / PT_PER_CM
            assert size_cm == pytest.approx([info["Width"] / 4.0, info["Height"] / 4.0], abs=1e-6)
            # and it lies within the panel's image extended over the allowance, on its texel grid
            corner = page_to_sheet(np.minimum(ctm[2, :2], ctm[2, :2] + np.diag(ctm[:2, :2])), view) - placed.offset
            steps = (corner - tex[textured[0]].origin) * 4.0
            assert np.abs(steps - np.round(steps)).max() < 1e-4
    assert touched >= 2


def test_checkerboard_fabric_lands_at_one_to_one(tmp_path):
    """A checkerboard of 1 cm squares, 5 texels each: the image's placement
    matrix puts its corner at origin + offset on the sheet and one texel at 1/5
    cm; rasterised at 100 dpi (pdftoppm), a square measures 39.4 px."""
    pattern = square_pattern(14.0)
    tex = {"square": fabric(pattern.panels["square"], 5.0, colour=checkerboard)}
    layout = layout_pattern(pattern)
    assert tile_grid(layout) == (1, 1)
    out = save_pdf(pattern, tmp_path / "c.pdf", textures=tex)
    pages = read_pdf(out.read_bytes())
    view = tile_view(layout, 0, 0)
    (info, ctm), = pages[1].images
    assert (info["Width"], info["Height"]) == (70, 70)
    lower_left = page_to_sheet(ctm[2, :2] + np.minimum(np.diag(ctm[:2, :2]), 0), view)
    assert lower_left == pytest.approx(layout.panels["square"].offset + tex["square"].origin, abs=1e-6)
    if shutil.which("pdftoppm") is None:
        pytest.skip("pdftoppm (poppler-utils) is not installed: the placement matrix is checked, the raster is not")
    from PIL import Image

    subprocess.run(["pdftoppm", "-r", "100", "-f", "2", "-l", "2", "-png", str(out), str(tmp_path / "r")], check=True)
    px = np.asarray(Image.open(next(tmp_path.glob("r*.png"))).convert("RGB")).astype(int)
    red, blue = (px[..., 0] > 150) & (px[..., 2] < 100), (px[..., 2] > 150) & (px[..., 0] < 100)
    per_cm = 100 / 2.54
    sheet = layout.panels["square"].offset
    # a row 2.5 cm and a column 1.6 cm into the panel (clear of the name and the edge ids), in page pixels from the top left
    y_px = round((PAPER_SIZES["A4"][1] - 1.0 - (sheet[1] + 2.5 - view[0, 1])) * per_cm)
    x_px = round((1.0 + sheet[0] + 1.6 - view[0, 0]) * per_cm)
    for line, colour in ((red[y_px], blue[y_px]), (red[:, x_px], blue[:, x_px])):
        painted = np.nonzero(line | colour)[0]
        changes = np.nonzero(np.diff(line[painted[0]:painted[-1] + 1].astype(int)))[0]
        widths = np.diff(changes)
        assert len(widths) >= 10
        assert np.median(widths) == pytest.approx(per_cm, abs=1.0)
        assert (np.abs(widths - per_cm) <= 1.5).all(), widths
    # the squares start where the panel does: its lower-left corner is a red square's
    x0 = round((1.0 + sheet[0] - view[0, 0]) * per_cm)
    assert red[y_px, x0 + 3:x0 + 30].all() and blue[y_px, x0 + 45:x0 + 70].all()


# --------------------------------------------------------------------------- bad input
def test_bad_textures_fail_clearly(tmp_path):
    pattern = square_pattern(10.0)
    good = fabric(pattern.panels["square"], 2.0)
    for call in (lambda t: save_pdf(pattern, tmp_path / "p.pdf", textures=t),
                 lambda t: export_pattern(pattern, tmp_path / "p.svg", textures=t)):
        with pytest.raises(ValueError, match=r"textures: 'sleeve' is not a panel.*square"):
            call({"sleeve": good})
        with pytest.raises(ValueError, match=r"textures\['square'\]: expected a PanelImage, got ndarray"):
            call({"square": good.image})
        with pytest.raises(ValueError, match="textures: expected a mapping.*list"):
            call([good])
    for ext in (".png", ".dxf"):
        with pytest.raises(ValueError, match=rf"\{ext} cannot carry a fabric image"):
            export_pattern(pattern, tmp_path / f"p{ext}", textures={"square": good})
    assert export_pattern(pattern, tmp_path / "p.png", textures={}).exists()


def test_export_pattern_passes_textures_through(tmp_path):
    pattern = square_pattern(10.0)
    tex = {"square": fabric(pattern.panels["square"], 2.0)}
    pdf = export_pattern(pattern, tmp_path / "p.PDF", seam_allowance=1.0, textures=tex)
    assert any(p.images for p in read_pdf(pdf.read_bytes()))
    svg = export_pattern(pattern, tmp_path / "p.svg", textures=tex)
    assert svg.read_text().count("<image ") == 1
