"""A pure-Python stand-in for Blender's `mathutils`, as far as the vendored
MORSE modules use it (Transformation3d, Robot.apply_speed, Waypoint,
MorseEncoder).

What it cannot model: Blender stores single-precision floats, so MORSE's
values carried float32 artefacts (0.10000000149011612); these are doubles.
Only what the oracle's components call exists; anything else raises
AttributeError, which shows up as an oracle error, never as silent output.
"""

import math

__all__ = ["Vector", "Matrix", "Euler", "Quaternion"]


def _real(x):
    """Blender reads sequence items with PyFloat_AsDouble: numbers only."""
    if not isinstance(x, (int, float)):
        raise TypeError("must be real number, not %s" % type(x).__name__)
    return float(x)


class Vector:
    def __init__(self, seq=(0.0, 0.0, 0.0)):
        self._v = [x if type(x) is float else _real(x) for x in seq]

    # sequence protocol
    def __len__(self):
        return len(self._v)

    def __iter__(self):
        return iter(self._v)

    def __getitem__(self, i):
        if type(i) is int:
            return self._v[i]
        if isinstance(i, slice):
            return tuple(self._v[i])  # Blender returns a tuple for slices
        return self._v[i]

    def __setitem__(self, i, value):
        if isinstance(i, slice):
            vals = [_real(x) for x in value]
            if len(vals) != len(self._v[i]):
                raise ValueError("Vector slice assignment: size mismatch")
            self._v[i] = vals
        else:
            self._v[i] = _real(value)

    def __repr__(self):
        return "Vector((%s))" % ", ".join(repr(x) for x in self._v)

    def _axis(i):
        def get(self):
            return self._v[i]

        def put(self, value):
            self._v[i] = float(value)
        return property(get, put)

    x, y, z, w = _axis(0), _axis(1), _axis(2), _axis(3)
    del _axis

    # Blender's rich comparison: a Vector never equals a non-Vector.
    def __eq__(self, other):
        return isinstance(other, Vector) and self._v == other._v

    def __ne__(self, other):
        return not self.__eq__(other)

    __hash__ = None

    def copy(self):
        return Vector(self._v)

    def __neg__(self):
        return Vector(-x for x in self._v)

    def __add__(self, other):
        return Vector(a + b for a, b in zip(self._v, other))

    def __sub__(self, other):
        return Vector(a - b for a, b in zip(self._v, other))

    def __mul__(self, k):
        if isinstance(k, (int, float)):
            return Vector(a * k for a in self._v)
        return NotImplemented

    __rmul__ = __mul__

    def __truediv__(self, k):
        return Vector(a / k for a in self._v)

    def dot(self, other):
        return sum(a * b for a, b in zip(self._v, other))

    def cross(self, other):
        a, b = self._v, list(other)
        return Vector((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                       a[0] * b[1] - a[1] * b[0]))

    @property
    def length(self):
        return math.sqrt(self.dot(self))

    def normalized(self):
        n = self.length
        return Vector(self._v) if n == 0 else self / n

    def angle(self, other, fallback=None):
        la, lb = self.length, Vector(other).length
        if la == 0 or lb == 0:
            if fallback is not None:
                return fallback
            raise ValueError("Vector.angle(other): zero length vectors have no valid angle")
        c = max(-1.0, min(1.0, self.dot(other) / (la * lb)))
        return math.acos(c)

    def rotate(self, rot):
        """In place, by a 3x3 Matrix (or anything with to_matrix())."""
        m = rot if isinstance(rot, Matrix) else rot.to_matrix()
        self._v = (m.to_3x3() * self)._v

    def to_tuple(self):
        return tuple(self._v)


class Matrix:
    def __init__(self, rows=None):
        if rows is None:
            rows = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
        self._rows = [Vector(r) for r in rows]

    @classmethod
    def Identity(cls, n):
        return cls([[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)])

    def __len__(self):
        return len(self._rows)

    def __iter__(self):
        return iter(self._rows)

    def __getitem__(self, i):
        return self._rows[i]  # a row, mutable in place as in Blender

    def __repr__(self):
        return "Matrix((%s))" % ", ".join(repr(r[:]) for r in self._rows)

    @property
    def _n(self):
        return len(self._rows)

    def copy(self):
        return Matrix([r[:] for r in self._rows])

    def transposed(self):
        n = self._n
        return Matrix([[self._rows[j][i] for j in range(n)] for i in range(n)])

    def __mul__(self, other):  # Blender 2.7x: `*` is the matrix product
        n = self._n
        a = [r._v for r in self._rows]
        if isinstance(other, Matrix):
            b = [r._v for r in other._rows]
            cols = list(zip(*b))
            return Matrix([[sum(x * y for x, y in zip(row, col)) for col in cols] for row in a])
        if isinstance(other, (Vector, list, tuple)):
            v = list(other)
            if len(v) == 3:  # the common cases, unrolled
                x, y, z = v
                if n == 4:  # a 3-vector times a 4x4: affine point
                    return Vector([r[0] * x + r[1] * y + r[2] * z + r[3] for r in a[:3]])
                if n == 3:
                    return Vector([r[0] * x + r[1] * y + r[2] * z for r in a])
            if len(v) == n - 1:  # a 3-vector times a 4x4: affine point
                v = v + [1.0]
                return Vector([sum(x * y for x, y in zip(a[i], v)) for i in range(n - 1)])
            return Vector([sum(x * y for x, y in zip(row, v)) for row in a])
        return NotImplemented

    def to_3x3(self):
        return Matrix([self._rows[i][0:3] for i in range(3)])

    def decompose(self):
        """(translation, rotation quaternion, scale) of an affine 4x4."""
        cols = [Vector([self._rows[i][j] for i in range(3)]) for j in range(3)]
        scale = Vector([c.length for c in cols])
        rot = Matrix([[self._rows[i][j] / (scale[j] or 1.0) for j in range(3)] for i in range(3)])
        return self.translation, rot.to_quaternion(), scale

    def to_4x4(self):
        if self._n == 4:
            return self.copy()
        a = [r._v for r in self._rows]
        return Matrix([a[0][:3] + [0.0], a[1][:3] + [0.0], a[2][:3] + [0.0],
                       [0.0, 0.0, 0.0, 1.0]])

    @property
    def translation(self):
        return Vector([self._rows[i][3] for i in range(3)])

    @translation.setter
    def translation(self, value):
        for i in range(3):
            self._rows[i][3] = value[i]

    def _inverse(self):
        n = self._n
        a = [list(r) + [1.0 if i == j else 0.0 for j in range(n)] for i, r in enumerate(self._rows)]
        for c in range(n):
            p = max(range(c, n), key=lambda r: abs(a[r][c]))
            if a[p][c] == 0:
                raise ValueError("Matrix.invert(ed): matrix does not have an inverse")
            a[c], a[p] = a[p], a[c]
            piv = a[c][c]
            a[c] = [x / piv for x in a[c]]
            for r in range(n):
                if r != c and a[r][c] != 0:
                    f = a[r][c]
                    a[r] = [x - f * y for x, y in zip(a[r], a[c])]
        return [row[n:] for row in a]

    def invert(self):
        self._rows = [Vector(r) for r in self._inverse()]

    def inverted(self):
        return Matrix(self._inverse())

    def to_euler(self, order="XYZ"):
        """Blender's mat3_normalized_to_eul2 (XYZ), the smaller solution."""
        m = self._rows
        cy = math.hypot(m[0][0], m[1][0])
        if cy > 16 * 1.1920929e-07:
            e1 = (math.atan2(m[2][1], m[2][2]), math.atan2(-m[2][0], cy), math.atan2(m[1][0], m[0][0]))
            e2 = (math.atan2(-m[2][1], -m[2][2]), math.atan2(-m[2][0], -cy),
                  math.atan2(-m[1][0], -m[0][0]))
            e = e1 if sum(map(abs, e1)) <= sum(map(abs, e2)) else e2
        else:
            e = (math.atan2(-m[1][2], m[1][1]), math.atan2(-m[2][0], cy), 0.0)
        return Euler(e)

    def to_quaternion(self):
        m = self._rows
        tr = m[0][0] + m[1][1] + m[2][2]
        if tr > 0:
            s = math.sqrt(tr + 1.0) * 2
            w, x = 0.25 * s, (m[2][1] - m[1][2]) / s
            y, z = (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s
        elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
            s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
            w, x = (m[2][1] - m[1][2]) / s, 0.25 * s
            y, z = (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s
        elif m[1][1] > m[2][2]:
            s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
            w, x = (m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s
            y, z = 0.25 * s, (m[1][2] + m[2][1]) / s
        else:
            s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
            w, x = (m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s
            y, z = (m[1][2] + m[2][1]) / s, 0.25 * s
        return Quaternion((w, x, y, z))


class Euler:
    def __init__(self, angles=(0.0, 0.0, 0.0), order="XYZ"):
        self.x, self.y, self.z = (float(a) for a in angles)

    def __iter__(self):
        return iter((self.x, self.y, self.z))

    def __getitem__(self, i):
        return (self.x, self.y, self.z)[i]

    def to_matrix(self):
        """R = Rz * Ry * Rx (Blender's XYZ order)."""
        cr, sr = math.cos(self.x), math.sin(self.x)
        cp, sp = math.cos(self.y), math.sin(self.y)
        cy, sy = math.cos(self.z), math.sin(self.z)
        return Matrix([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                       [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                       [-sp, cp * sr, cp * cr]])


class Quaternion:
    def __init__(self, wxyz=(1.0, 0.0, 0.0, 0.0)):
        self.w, self.x, self.y, self.z = (float(a) for a in wxyz)

    def __iter__(self):
        return iter((self.w, self.x, self.y, self.z))

    def conjugated(self):
        return Quaternion((self.w, -self.x, -self.y, -self.z))

    def to_euler(self, order="XYZ"):
        return self.to_matrix().to_euler(order)

    def __mul__(self, other):
        if isinstance(other, Quaternion):
            return Quaternion((
                self.w * other.w - self.x * other.x - self.y * other.y - self.z * other.z,
                self.w * other.x + self.x * other.w + self.y * other.z - self.z * other.y,
                self.w * other.y - self.x * other.z + self.y * other.w + self.z * other.x,
                self.w * other.z + self.x * other.y - self.y * other.x + self.z * other.w))
        if isinstance(other, (Vector, list, tuple)):
            return self.to_matrix() * Vector(other)
        return NotImplemented

    def to_matrix(self):
        w, x, y, z = self.w, self.x, self.y, self.z
        return Matrix([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
