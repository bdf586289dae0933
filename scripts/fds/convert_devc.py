#!/usr/bin/env python3
"""Convert FDS device output (CHID_devc.csv, CHID_hrr.csv) into the validation CSV layout.

The layout is the one of the shared FDS reference cases (see
/work/shared/reference/fds/README.md and validation/fds/README.md):

  one space (like closed-room):
    layer_height.csv, layer_temperature.csv, visibility.csv, soot_profile.csv,
    room_totals.csv, hrr.csv
  several spaces (like two-rooms):
    spaces_layer.csv, visibility.csv, soot_profile.csv (with a space column),
    flows.csv, hrr.csv

The devices are recognised from the FDS input file itself (its &DEVC lines), by
QUANTITY, SPATIAL_STATISTIC and coordinates, so the script needs the .fds file
that was run:

  * LAYER HEIGHT / UPPER TEMPERATURE / LOWER TEMPERATURE lines: one measurement
    column each; the column name is the part of the LAYER HEIGHT ID after the
    first '_' (LH_loc1 -> loc1).  UPPER/LOWER lines are matched by (x, y).
  * DENSITY (SPEC_ID SOOT) and TEMPERATURE lines with POINTS>1 at the same (x, y):
    vertical profiles of that column (FDS writes them as ID-1 ... ID-N).
  * VISIBILITY at a point: head-height visibility; DENSITY SOOT and TEMPERATURE
    point devices at the same XYZ are reported with it.  The name is the part of
    the ID after the first '_'.
  * VOLUME MEAN slabs of soot DENSITY and TEMPERATURE: horizontal means, one slab
    per cell layer.  Slabs with the same x/y extent form one "space"; its name is
    taken from IDs of the form SOOTMEAN_<space>_<NN> (else space1, space2, ...).
  * VOLUME INTEGRAL of soot DENSITY: soot mass of the space with the same x/y extent.
  * PRESSURE at a point: gauge pressure.
  * MASS FLOW + / MASS FLOW - (optionally SPEC_ID SOOT) over a plane: opening flows;
    the opening name is the ID without its _OUT / _IN / _SOOT_OUT suffix.

Derived quantities (computed here, per space, from the horizontal-mean profiles):
  * z_soot50 / z_soot10: scanning the mean soot profile down from the ceiling,
    the height where it first falls below 50 % (10 %) of the profile maximum,
    linear between cell centres.  H while the maximum is below 1e-5 kg/m3; 0 when
    even the lowest cell is above the threshold.
  * z_int of the mean T profile: FDS's LAYER HEIGHT (Janssens-Tran) formula applied
    to the horizontally averaged temperature profile.

Only the Python standard library is used.
"""

import argparse
import csv
import math
import os
import re
import sys

SOOT_MIN = 1.0e-5  # kg/m3; below this maximum mean soot the soot interfaces are H


class ConvertError(Exception):
    pass


# ----------------------------------------------------------------------------- .fds parsing

def parse_namelists(text):
    """Return a list of (GROUP, {PARAM: raw value string}) for every &GROUP ... / in text."""
    out = []
    i, n = 0, len(text)
    while True:
        i = text.find('&', i)
        if i < 0:
            break
        m = re.match(r'&([A-Za-z_]+)', text[i:])
        line_start = text.rfind('\n', 0, i) + 1
        if not m or text[line_start:i].strip():  # a namelist starts a line; '&' elsewhere is comment text
            i += 1
            continue
        group = m.group(1).upper()
        j = i + len(m.group(0))
        quote = None
        body_start = j
        while j < n:
            ch = text[j]
            if quote:
                if ch == quote:
                    quote = None
            elif ch in ('"', "'"):
                quote = ch
            elif ch == '/':
                break
            j += 1
        if j >= n:
            raise ConvertError('unterminated &%s namelist (no closing /)' % group)
        out.append((group, parse_params(text[body_start:j])))
        i = j + 1
    return out


def parse_params(body):
    """Parse NAME=value pairs of a namelist body; quoted strings may contain anything."""
    quoted = []

    def hide(m):
        quoted.append(m.group(0))
        return '\x00%d\x00' % (len(quoted) - 1)

    masked = re.sub(r"'[^']*'|\"[^\"]*\"", hide, body)
    parts = re.split(r'([A-Za-z_][A-Za-z0-9_]*(?:\([0-9:, ]*\))?)\s*=', masked)
    params = {}
    for k in range(1, len(parts) - 1, 2):
        val = parts[k + 1].strip().rstrip(',').strip()
        val = re.sub('\x00(\\d+)\x00', lambda m: quoted[int(m.group(1))], val)
        params[parts[k].upper()] = val
    return params


def pstr(params, key, default=None):
    v = params.get(key)
    if v is None:
        return default
    v = v.strip()
    if len(v) >= 2 and v[0] in '\'"' and v[-1] == v[0]:
        return v[1:-1]
    return v


def pfloats(params, key):
    v = params.get(key)
    if v is None:
        return None
    try:
        return [float(x) for x in v.replace(',', ' ').split()]
    except ValueError:
        raise ConvertError('cannot read %s=%s as numbers' % (key, v))


class Devc:
    def __init__(self, params):
        self.id = pstr(params, 'ID')
        if not self.id:
            raise ConvertError('a &DEVC line has no ID')
        self.quantity = (pstr(params, 'QUANTITY') or '').upper()
        self.spec = (pstr(params, 'SPEC_ID') or '').upper()
        self.stat = (pstr(params, 'SPATIAL_STATISTIC') or '').upper()
        self.xb = pfloats(params, 'XB')
        self.xyz = pfloats(params, 'XYZ')
        pts = pstr(params, 'POINTS')
        self.points = int(float(pts)) if pts else 1
        if self.xb is not None and len(self.xb) != 6:
            raise ConvertError('DEVC %s: XB must have 6 numbers' % self.id)
        if self.xyz is not None and len(self.xyz) != 3:
            raise ConvertError('DEVC %s: XYZ must have 3 numbers' % self.id)

    @property
    def is_soot(self):
        return self.quantity == 'DENSITY' and self.spec == 'SOOT'

    def xy(self):
        if self.xyz is not None:
            return (self.xyz[0], self.xyz[1])
        return ((self.xb[0] + self.xb[1]) / 2.0, (self.xb[2] + self.xb[3]) / 2.0)


def suffix(devc_id):
    return devc_id.split('_', 1)[1] if '_' in devc_id else devc_id


def same(a, b, tol=1e-6):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def read_fds(path):
    try:
        with open(path) as fh:
            text = fh.read()
    except OSError as e:
        raise ConvertError('cannot read FDS input %s: %s' % (path, e))
    nls = parse_namelists(text)
    chid = None
    devcs = []
    for group, params in nls:
        if group == 'HEAD':
            chid = pstr(params, 'CHID')
        elif group == 'DEVC':
            devcs.append(Devc(params))
    if chid is None:
        raise ConvertError('%s has no &HEAD CHID=...' % path)
    if not devcs:
        raise ConvertError('%s has no &DEVC lines' % path)
    return chid, devcs


# ----------------------------------------------------------------------------- case model

class Space:
    def __init__(self, name, rect):
        self.name, self.rect = name, rect
        self.soot_slabs = []  # (z0, z1, devc id)
        self.tmp_slabs = []
        self.mass_id = None

    def contains(self, x, y):
        x0, x1, y0, y1 = self.rect
        return x0 - 1e-6 <= x <= x1 + 1e-6 and y0 - 1e-6 <= y <= y1 + 1e-6


class Column:
    def __init__(self, name, x, y):
        self.name, self.x, self.y = name, x, y
        self.lh = self.ut = self.lt = None
        self.soot_line = self.tmp_line = None  # Devc with POINTS
        self.space = None


class HeadPoint:
    def __init__(self, name, xyz):
        self.name, self.xyz = name, xyz
        self.vis = self.soot = self.tmp = None
        self.space = None


class Opening:
    def __init__(self, name):
        self.name = name
        self.out = self.inn = self.soot_out = None


def build_model(devcs):
    spaces = []
    columns = []
    heads = []
    openings = {}
    pressure = None

    def space_for(rect, devc_id):
        for s in spaces:
            if same(s.rect, rect):
                return s
        m = re.match(r'(?:SOOT|TMP)MEAN_(.+)_\d+$', devc_id)
        name = m.group(1) if m else 'space%d' % (len(spaces) + 1)
        s = Space(name, rect)
        spaces.append(s)
        return s

    # spaces from VOLUME MEAN slabs
    for d in devcs:
        if d.stat == 'VOLUME MEAN' and d.xb is not None and (d.is_soot or d.quantity == 'TEMPERATURE'):
            s = space_for(tuple(d.xb[:4]), d.id)
            (s.soot_slabs if d.is_soot else s.tmp_slabs).append((d.xb[4], d.xb[5], d.id))
    if not spaces:
        raise ConvertError('no VOLUME MEAN soot/temperature slabs found in the FDS input')
    for s in spaces:
        s.soot_slabs.sort()
        s.tmp_slabs.sort()
        if len(s.soot_slabs) != len(s.tmp_slabs) or any(
                not same(a[:2], b[:2]) for a, b in zip(s.soot_slabs, s.tmp_slabs)):
            raise ConvertError('space %s: soot and temperature VOLUME MEAN slabs do not match' % s.name)
        for a, b in zip(s.soot_slabs, s.soot_slabs[1:]):
            if abs(a[1] - b[0]) > 1e-6:
                raise ConvertError('space %s: VOLUME MEAN slabs are not contiguous (%g-%g then %g-%g)'
                                   % (s.name, a[0], a[1], b[0], b[1]))
    for d in devcs:
        if d.stat == 'VOLUME INTEGRAL' and d.is_soot and d.xb is not None:
            for s in spaces:
                if same(s.rect, d.xb[:4]):
                    s.mass_id = d.id

    # columns
    for d in devcs:
        if d.quantity == 'LAYER HEIGHT':
            x, y = d.xy()
            columns.append(Column(suffix(d.id), x, y))
    for c in columns:
        for d in devcs:
            if d.xb is None:
                continue
            x, y = d.xy()
            if not same((x, y), (c.x, c.y)):
                continue
            if d.quantity == 'LAYER HEIGHT':
                c.lh = d.id
            elif d.quantity == 'UPPER TEMPERATURE':
                c.ut = d.id
            elif d.quantity == 'LOWER TEMPERATURE':
                c.lt = d.id
            elif d.points > 1 and d.is_soot:
                c.soot_line = d
            elif d.points > 1 and d.quantity == 'TEMPERATURE':
                c.tmp_line = d
        for s in spaces:
            if s.contains(c.x, c.y):
                c.space = s
                break

    # head-height points
    for d in devcs:
        if d.quantity == 'VISIBILITY' and d.xyz is not None:
            h = HeadPoint(suffix(d.id), d.xyz)
            h.vis = d.id
            heads.append(h)
    for h in heads:
        for d in devcs:
            if d.xyz is not None and same(d.xyz, h.xyz) and d.stat == '':
                if d.is_soot:
                    h.soot = d.id
                elif d.quantity == 'TEMPERATURE':
                    h.tmp = d.id
        for s in spaces:
            if s.contains(h.xyz[0], h.xyz[1]):
                h.space = s
                break

    for d in devcs:
        if d.quantity == 'PRESSURE' and pressure is None:
            pressure = d.id
        if d.quantity in ('MASS FLOW +', 'MASS FLOW -'):
            m = re.match(r'(.+?)_(SOOT_OUT|OUT|IN)$', d.id)
            name = m.group(1) if m else d.id
            op = openings.setdefault(name, Opening(name))
            if d.quantity == 'MASS FLOW +' and d.spec == 'SOOT':
                op.soot_out = d.id
            elif d.quantity == 'MASS FLOW +' and not d.spec:
                op.out = d.id
            elif d.quantity == 'MASS FLOW -' and not d.spec:
                op.inn = d.id
    return spaces, columns, heads, list(openings.values()), pressure


# ----------------------------------------------------------------------------- FDS CSV reading

def read_fds_csv(path):
    """FDS CSV: first row units, second row quantity/ID names, then data. Returns (names, rows)."""
    try:
        with open(path, newline='') as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        raise ConvertError('cannot read %s: %s' % (path, e))
    if len(rows) < 3:
        raise ConvertError('%s has no data rows (is the run finished or at least started?)' % path)
    names = [c.strip() for c in rows[1]]
    data = []
    for k, r in enumerate(rows[2:], start=3):
        if not r or all(not c.strip() for c in r):
            continue
        if len(r) != len(names):
            # an incomplete last line of a run that is still going: stop there
            if k == len(rows):
                break
            raise ConvertError('%s line %d has %d fields, header has %d' % (path, k, len(r), len(names)))
        try:
            data.append([float(c) for c in r])
        except ValueError:
            raise ConvertError('%s line %d: non-numeric value' % (path, k))
    if not data:
        raise ConvertError('%s has no complete data rows' % path)
    return names, data


class Table:
    def __init__(self, path):
        self.path = path
        self.names, self.rows = read_fds_csv(path)
        self.index = {n: i for i, n in enumerate(self.names)}

    def col(self, name):
        if name not in self.index:
            raise ConvertError('column %r not found in %s' % (name, self.path))
        i = self.index[name]
        return [r[i] for r in self.rows]

    def has(self, name):
        return name in self.index


# ----------------------------------------------------------------------------- derived quantities

def soot_interface(zc, s, frac, H):
    smax = max(s)
    if smax < SOOT_MIN:
        return H
    thr = frac * smax
    n = len(s)
    k = n - 1
    while k >= 0 and s[k] < thr:   # skip a top region already below the threshold
        k -= 1
    while k >= 1 and s[k - 1] >= thr:
        k -= 1
    if k <= 0:
        return 0.0
    lo, hi = k - 1, k          # s[lo] < thr <= s[hi]
    return zc[lo] + (thr - s[lo]) / (s[hi] - s[lo]) * (zc[hi] - zc[lo])


def janssens_tran(dz, T_c):
    T = [t + 273.15 for t in T_c]
    H = sum(dz)
    I1 = sum(d * t for d, t in zip(dz, T))
    I2 = sum(d / t for d, t in zip(dz, T))
    Tl = T[0]
    den = I1 + I2 * Tl * Tl - 2.0 * Tl * H
    if abs(den) <= 1e-12:
        return H
    zint = Tl * (I1 * I2 - H * H) / den
    # mean T above zint
    z = 0.0
    I3 = 0.0
    for d, t in zip(dz, T):
        z0, z1 = z, z + d
        if z0 >= zint:
            I3 += t * d
        elif z1 > zint:
            I3 += t * (z1 - zint)
        z = z1
    Tup = I3 / (H - zint) if H - zint > 1e-12 else Tl
    if Tup - Tl < 1.0:
        return H
    return min(zint, H)


# ----------------------------------------------------------------------------- writing

def fmt(v):
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ''
    return '%.6g' % v


def write_csv(path, header, rows):
    with open(path, 'w', newline='') as fh:
        w = csv.writer(fh, lineterminator='\n')
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(v) for v in r])


def profile_times(times, dt):
    """Indices of the rows nearest to multiples of dt (within dt/2)."""
    idx = []
    m = 0
    tmax = times[-1]
    while m * dt <= tmax + 0.5:
        target = m * dt
        best = min(range(len(times)), key=lambda i: abs(times[i] - target))
        if abs(times[best] - target) <= min(0.5, dt / 2):
            if not idx or idx[-1] != best:
                idx.append(best)
        m += 1
    return idx


def convert(args):
    chid, devcs = read_fds(args.fds)
    run_dir = args.run_dir or os.path.dirname(os.path.abspath(args.fds))
    devc_path = args.devc or os.path.join(run_dir, chid + '_devc.csv')
    hrr_path = args.hrr or os.path.join(run_dir, chid + '_hrr.csv')
    dv = Table(devc_path)
    hr = Table(hrr_path)
    spaces, columns, heads, openings, pressure = build_model(devcs)

    # check that every device we use is in the devc file
    needed = []
    for s in spaces:
        needed += [x[2] for x in s.soot_slabs + s.tmp_slabs]
    for c in columns:
        needed += [x for x in (c.lh, c.ut, c.lt) if x]
    missing = [n for n in needed if not dv.has(n)]
    if missing:
        raise ConvertError('%s lacks %d device columns from %s, e.g. %s (wrong .fds file?)'
                           % (devc_path, len(missing), args.fds, ', '.join(missing[:3])))

    layout = args.layout
    if layout == 'auto':
        layout = 'single' if len(spaces) == 1 else 'multi'
    if layout == 'single' and len(spaces) != 1:
        raise ConvertError('--layout single needs exactly one space, found %d' % len(spaces))

    os.makedirs(args.out, exist_ok=True)
    t = dv.col(dv.names[0])
    nt = len(t)

    # per space: profiles and derived interfaces
    prof = {}
    for s in spaces:
        zc = [(a + b) / 2 for a, b, _ in s.soot_slabs]
        dz = [b - a for a, b, _ in s.soot_slabs]
        H = s.soot_slabs[-1][1]
        if abs(s.soot_slabs[0][0]) > 1e-6:
            raise ConvertError('space %s: the lowest VOLUME MEAN slab starts at z=%g, not at the floor'
                               % (s.name, s.soot_slabs[0][0]))
        soot = [dv.col(x[2]) for x in s.soot_slabs]
        tmp = [dv.col(x[2]) for x in s.tmp_slabs]
        s50, s10, zjt = [], [], []
        for i in range(nt):
            sp = [col[i] for col in soot]
            tp = [col[i] for col in tmp]
            s50.append(soot_interface(zc, sp, 0.5, H))
            s10.append(soot_interface(zc, sp, 0.1, H))
            zjt.append(janssens_tran(dz, tp))
        prof[s.name] = dict(zc=zc, H=H, soot=soot, tmp=tmp, s50=s50, s10=s10, zjt=zjt)

    def colv(name):
        return dv.col(name) if name else [float('nan')] * nt

    def line_values(line):
        if line is None:
            return None
        names = ['%s-%d' % (line.id, k) for k in range(1, line.points + 1)]
        miss = [n for n in names if not dv.has(n)]
        if miss:
            raise ConvertError('%s lacks the POINTS columns of %s (e.g. %s)' % (devc_path, line.id, miss[0]))
        return [dv.col(n) for n in names]

    pidx = profile_times(t, args.profile_dt)
    written = []

    if layout == 'single':
        s = spaces[0]
        p = prof[s.name]
        # layer_height.csv
        hdr = ['time_s'] + ['z_int_%s_m' % c.name for c in columns] + \
              ['z_int_locmean_m', 'z_int_of_mean_T_profile_m', 'z_soot10_mean_profile_m', 'z_soot50_mean_profile_m']
        lh = [dv.col(c.lh) for c in columns]
        rows = []
        for i in range(nt):
            vals = [col[i] for col in lh]
            rows.append([t[i]] + vals + [sum(vals) / len(vals) if vals else float('nan'),
                                          p['zjt'][i], p['s10'][i], p['s50'][i]])
        write_csv(os.path.join(args.out, 'layer_height.csv'), hdr, rows)
        written.append('layer_height.csv')
        # layer_temperature.csv
        hdr = ['time_s'] + ['T_upper_%s_C' % c.name for c in columns] + ['T_lower_%s_C' % c.name for c in columns]
        cols = [colv(c.ut) for c in columns] + [colv(c.lt) for c in columns]
        write_csv(os.path.join(args.out, 'layer_temperature.csv'), hdr,
                  [[t[i]] + [c[i] for c in cols] for i in range(nt)])
        written.append('layer_temperature.csv')
        # soot_profile.csv
        lines_s = [(c, line_values(c.soot_line)) for c in columns if c.soot_line is not None]
        lines_t = [(c, line_values(c.tmp_line)) for c in columns if c.tmp_line is not None]
        for c, v in lines_s + lines_t:
            if len(v) != len(p['zc']):
                raise ConvertError('profile line at %s has %d points, the space has %d cell layers'
                                   % (c.name, len(v), len(p['zc'])))
        hdr = ['time_s', 'z_m', 'soot_mean_kg_m3'] + ['soot_%s_kg_m3' % c.name for c, _ in lines_s] + \
              ['T_mean_C'] + ['T_%s_C' % c.name for c, _ in lines_t]
        rows = []
        for i in pidx:
            for k, z in enumerate(p['zc']):
                rows.append([t[i], z, p['soot'][k][i]] + [v[k][i] for _, v in lines_s] +
                            [p['tmp'][k][i]] + [v[k][i] for _, v in lines_t])
        write_csv(os.path.join(args.out, 'soot_profile.csv'), hdr, rows)
        written.append('soot_profile.csv')
        # room_totals.csv
        hdr = ['time_s', 'soot_mass_in_room_kg']
        cols = [colv(s.mass_id)]
        if pressure:
            hdr.append('pressure_rel_ambient_Pa')
            cols.append(dv.col(pressure))
        for op in openings:
            nm = op.name.lower()
            for suf, did in (('mass_flow_out_kg_s', op.out), ('mass_flow_in_kg_s', op.inn),
                             ('soot_flow_out_kg_s', op.soot_out)):
                if did:
                    hdr.append('%s_%s' % (nm, suf))
                    cols.append(dv.col(did))
        write_csv(os.path.join(args.out, 'room_totals.csv'), hdr,
                  [[t[i]] + [c[i] for c in cols] for i in range(nt)])
        written.append('room_totals.csv')
    else:
        # spaces_layer.csv
        hdr = ['time_s'] + ['%s_z_soot50_m' % s.name for s in spaces] + ['%s_z_soot10_m' % s.name for s in spaces] + \
              ['%s_z_int_of_mean_T_profile_m' % s.name for s in spaces] + \
              ['z_int_%s_m' % c.name for c in columns] + ['T_upper_%s_C' % c.name for c in columns] + \
              ['T_lower_%s_C' % c.name for c in columns]
        cols = [prof[s.name]['s50'] for s in spaces] + [prof[s.name]['s10'] for s in spaces] + \
               [prof[s.name]['zjt'] for s in spaces] + [dv.col(c.lh) for c in columns] + \
               [colv(c.ut) for c in columns] + [colv(c.lt) for c in columns]
        write_csv(os.path.join(args.out, 'spaces_layer.csv'), hdr,
                  [[t[i]] + [c[i] for c in cols] for i in range(nt)])
        written.append('spaces_layer.csv')
        # soot_profile.csv
        rows = []
        for i in pidx:
            for s in spaces:
                p = prof[s.name]
                for k, z in enumerate(p['zc']):
                    rows.append([t[i], s.name, z, p['soot'][k][i], p['tmp'][k][i]])
        write_csv(os.path.join(args.out, 'soot_profile.csv'),
                  ['time_s', 'space', 'z_m', 'soot_mean_kg_m3', 'T_mean_C'], rows)
        written.append('soot_profile.csv')
        # flows.csv
        hdr = ['time_s'] + ['sootmass_%s_kg' % s.name for s in spaces]
        cols = [colv(s.mass_id) for s in spaces]
        for op in openings:
            nm = op.name.lower()
            for suf, did in (('out_kg_per_s', op.out), ('in_kg_per_s', op.inn), ('soot_out_kg_per_s', op.soot_out)):
                if did:
                    hdr.append('%s_%s' % (nm, suf))
                    cols.append(dv.col(did))
        if pressure:
            hdr.append('pressure_rel_ambient_Pa')
            cols.append(dv.col(pressure))
        write_csv(os.path.join(args.out, 'flows.csv'), hdr, [[t[i]] + [c[i] for c in cols] for i in range(nt)])
        written.append('flows.csv')

    # visibility.csv (both layouts)
    if heads:
        hdr = ['time_s'] + ['visibility_%s_m' % h.name for h in heads] + \
              ['soot_head_%s_kg_m3' % h.name for h in heads] + ['T_head_%s_C' % h.name for h in heads]
        cols = [dv.col(h.vis) for h in heads] + [colv(h.soot) for h in heads] + [colv(h.tmp) for h in heads]
        write_csv(os.path.join(args.out, 'visibility.csv'), hdr, [[t[i]] + [c[i] for c in cols] for i in range(nt)])
        written.append('visibility.csv')

    # hrr.csv
    th = hr.col(hr.names[0])
    hmap = [('hrr_kW', 'HRR'), ('q_radi_kW', 'Q_RADI'), ('q_conv_kW', 'Q_CONV'), ('q_cond_kW', 'Q_COND'),
            ('q_total_kW', 'Q_TOTAL')]
    hdr = ['time_s'] + [a for a, b in hmap if hr.has(b)]
    cols = [hr.col(b) for a, b in hmap if hr.has(b)]
    if not hr.has('HRR'):
        raise ConvertError('%s has no HRR column' % hrr_path)
    write_csv(os.path.join(args.out, 'hrr.csv'), hdr, [[th[i]] + [c[i] for c in cols] for i in range(len(th))])
    written.append('hrr.csv')

    if args.summary:
        print_summary(t, spaces, prof, columns, heads, dv, layout, args.summary_dt, hr)
    for w in written:
        print('wrote %s' % os.path.join(args.out, w), file=sys.stderr)


def vis_below(t, v, limit=10.0, hold=10.0):
    """First time from which v stays below limit for at least hold seconds (None if never)."""
    n = len(t)
    for i in range(n):
        if v[i] >= limit:
            continue
        j = i
        ok = True
        while j < n and t[j] - t[i] < hold:
            if v[j] >= limit:
                ok = False
                break
            j += 1
        if ok and j < n:
            return t[i]
        if ok and j >= n and t[-1] - t[i] >= hold - 1.01:
            return t[i]
    return None


def print_summary(t, spaces, prof, columns, heads, dv, layout, dt, hr):
    print('\n## summary')
    times = profile_times(t, dt)
    lh = {c.name: dv.col(c.lh) for c in columns}
    ut = {c.name: (dv.col(c.ut) if c.ut else None) for c in columns}
    for s in spaces:
        cs = [c for c in columns if c.space is s]
        p = prof[s.name]
        print('\n### space %s (H = %g m)\n' % (s.name, p['H']))
        print('| t (s) | FDS LAYER HEIGHT, mean of %d columns (m) | range over the columns (m) | same method on mean T '
              'profile (m) | soot 50 %% height (m) | soot 10 %% height (m) | upper T mean (C) |' % len(cs))
        print('|---:|---:|---:|---:|---:|---:|---:|')
        for i in times[1:]:
            vals = [lh[c.name][i] for c in cs]
            uts = [ut[c.name][i] for c in cs if ut[c.name] is not None]
            print('| %.0f | %.2f | %.2f-%.2f | %.2f | %.2f | %.2f | %.0f |' % (
                round(t[i]), sum(vals) / len(vals), min(vals), max(vals), p['zjt'][i], p['s50'][i], p['s10'][i],
                sum(uts) / len(uts) if uts else float('nan')))
    print('\n### visibility at head height\n')
    for h in heads:
        v = dv.col(h.vis)
        tb = vis_below(t, v)
        t5 = vis_below(t, v, 5.0)
        print('* %s (%s): first stays below 10 m for at least 10 s from %s s; below 5 m (10 s) from %s s; '
              'at the end %.2f m' % (
            h.name, ', '.join('%g' % x for x in h.xyz), 'never' if tb is None else '%.0f' % tb,
            'never' if t5 is None else '%.0f' % t5, v[-1]))
    q = hr.col('HRR')
    th = hr.col(hr.names[0])
    print('\n* HRR at end %.1f kW; t_end %.1f s' % (q[-1], th[-1]))


def main(argv=None):
    ap = argparse.ArgumentParser(
        description='Convert FDS CHID_devc.csv / CHID_hrr.csv into the validation CSV layout '
                    '(layer_height, layer_temperature, visibility, soot_profile, room_totals, hrr; or for '
                    'several spaces: spaces_layer, visibility, soot_profile, flows, hrr).',
        epilog='Example: convert_devc.py validation/fds/bedroom/bedroom.fds --run-dir /work/fds-runs/bedroom '
               '--out validation/fds/bedroom --summary')
    ap.add_argument('fds', help='the FDS input file that was run (its &HEAD CHID and &DEVC lines are read)')
    ap.add_argument('--run-dir', help='folder with CHID_devc.csv and CHID_hrr.csv (default: the .fds file folder)')
    ap.add_argument('--devc', help='explicit path of CHID_devc.csv (overrides --run-dir)')
    ap.add_argument('--hrr', help='explicit path of CHID_hrr.csv (overrides --run-dir)')
    ap.add_argument('--out', required=True, help='output folder for the CSV files (created if missing)')
    ap.add_argument('--layout', choices=('auto', 'single', 'multi'), default='auto',
                    help='single: closed-room layout; multi: two-rooms layout (per-space columns); '
                         'auto: single for one space, multi otherwise (default)')
    ap.add_argument('--profile-dt', type=float, default=5.0, help='interval of soot_profile.csv rows in s (default 5)')
    ap.add_argument('--summary', action='store_true', help='print a markdown layer-height table and visibility times')
    ap.add_argument('--summary-dt', type=float, default=15.0, help='interval of the summary table in s (default 15)')
    args = ap.parse_args(argv)
    if args.profile_dt <= 0 or args.summary_dt <= 0:
        ap.error('--profile-dt and --summary-dt must be positive')
    try:
        convert(args)
    except ConvertError as e:
        print('convert_devc.py: error: %s' % e, file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
