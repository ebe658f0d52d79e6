"""A second, independent reading of map_server's map format for the map_server / map_saver
rostests: the YAML (PyYAML) and the PGM (P5 / P2) parsed here, pixels turned into cells by
map_server's documented rules (negate; p = (255 - v) / 255; trinary, scale, raw), row 0 at the
bottom. The C++ loader under test (mbot_core/common/map_io) shares no code with this."""
import os

import yaml


def read_pgm(path):
    """(width, height, pixels top row first, rescaled to 0..255) of a P5 or P2 file."""
    with open(path, 'rb') as f:
        data = f.read()
    magic = data[:2]
    assert magic in (b'P5', b'P2'), '%s: not a PGM (%r)' % (path, magic)
    pos, tokens = 2, []
    while len(tokens) < 3:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            while data[pos:pos + 1] not in (b'\n', b'\r', b''):
                pos += 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace() and data[pos:pos + 1] != b'#':
            pos += 1
        tokens.append(int(data[start:pos]))
    width, height, maxval = tokens
    if magic == b'P5':
        raw = list(data[pos + 1:pos + 1 + width * height])
    else:
        raw = [int(t) for t in data[pos:].split(b'#')[0].split()][:width * height]
    assert len(raw) == width * height, '%s: truncated' % path
    pixels = [(v * 255 + maxval // 2) // maxval for v in raw]
    return width, height, pixels


def cell_of(v, negate, occ, free, mode):
    if negate:
        v = 255 - v
    if mode == 'raw':
        return v if v <= 100 else -1
    p = (255 - v) / 255.0
    if p > occ:
        return 100
    if p < free:
        return 0
    if mode == 'trinary':
        return -1
    return int(1 + 98 * ((p - free) / (occ - free) if occ > free else 0.0))


def load_map(yaml_path):
    """dict(width, height, resolution, origin [x, y, yaw], cells row 0 at the bottom)."""
    with open(yaml_path) as f:
        doc = yaml.safe_load(f)
    image = doc['image']
    if not os.path.isabs(image):
        image = os.path.join(os.path.dirname(yaml_path), image)
    width, height, pixels = read_pgm(image)
    mode = doc.get('mode', 'trinary')
    negate = bool(int(doc['negate']))
    cells = []
    for row in range(height):
        img_row = height - 1 - row
        cells.extend(cell_of(pixels[img_row * width + col], negate, float(doc['occupied_thresh']),
                             float(doc['free_thresh']), mode) for col in range(width))
    return {'width': width, 'height': height, 'resolution': float(doc['resolution']),
            'origin': [float(v) for v in doc['origin']], 'cells': cells}


def saver_class(v, free, occ):
    """The grey level map_saver writes for cell value v with --free free --occ occ."""
    if 0 <= v <= free:
        return 254
    if v >= occ:
        return 0
    return 205


def write_pgm(path, width, height, pixels):
    with open(path, 'wb') as f:
        f.write(b'P5\n%d %d\n255\n' % (width, height))
        f.write(bytes(pixels))
