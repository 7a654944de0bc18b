"""Robot: a serial chain from a URDF, with its kinematics (metres, radians)."""

from __future__ import annotations

import codecs
import os
from importlib import resources
from xml.parsers import expat
from xml.sax.saxutils import quoteattr

import numpy as np

from . import _core
from .errors import InvalidInputError, URDFError, URDFNotFoundError

__all__ = ["Robot", "load_robot", "BUNDLED_ROBOTS", "as_vector", "check_backend"]

#: Bundled arms: name -> (URDF file in taylorik/urdf, base link, tip link).
BUNDLED_ROBOTS = {
    "planar5": ("planar5.urdf", "base_link", "tool0"),
    "puma560": ("puma560.urdf", "base_link", "tool0"),
    "ur5": ("ur5.urdf", "base_link", "tool0"),
    "panda": ("panda.urdf", "panda_link0", "panda_link8"),
    "iiwa14": ("iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"),
}


def check_radians(robot: "Robot", q: np.ndarray, name: str) -> np.ndarray:
    """Refuse joint values more than 2π outside a joint's limits: given in degrees, most likely.

    A revolute joint's values are radians; 45 for 45° lies far outside any real arm's
    limits, and planning from it gives a run that looks fine but is not the arm's.

    Parameters
    ----------
    robot : Robot
        The arm (its URDF limits; a joint without limits is not checked).
    q : numpy.ndarray, shape (dof,)
        Joint values (rad or m).
    name : str
        The argument's name, for the error message.

    Returns
    -------
    numpy.ndarray, shape (dof,)
        How far each value lies outside its joint's limits (rad or m; ≤ 0 inside).

    Raises
    ------
    InvalidInputError
        Naming the first such joint, its limits and the excess.
    """
    excess = np.maximum(robot.lower - q, q - robot.upper)  # finite q: −inf for a joint without limits
    far = excess > 2 * np.pi
    if not far.any():
        return excess
    j = int(np.flatnonzero(far)[0])
    raise InvalidInputError(
        f"{name}[{j}] = {q[j]:g} is outside joint {robot.joint_names[j]}'s limits "
        f"[{robot.lower[j]:g}, {robot.upper[j]:g}] by {excess[j]:.4g}, more than 2π: given in "
        f"degrees (or, for a prismatic joint, millimetres)? {name} is in radians and metres "
        f"(np.radians converts degrees)"
    )


def as_vector(value, size: int, name: str) -> np.ndarray:
    """``value`` as a finite float64 vector of length ``size``.

    Parameters
    ----------
    value : array_like
        The values (a joint vector: rad or m).
    size : int
        The length expected.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    numpy.ndarray, shape (size,)

    Raises
    ------
    InvalidInputError
        If ``value`` is not ``size`` finite real numbers.
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        v = value  # the usual case, without iscomplexobj's and asarray's Python wrappers
    else:
        if np.iscomplexobj(value):
            raise InvalidInputError(f"{name} must be real numbers (rad or m), not complex")
        try:
            v = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{name} must be a sequence of {size} numbers: {exc}") from None
    if v.ndim != 1 or v.shape[0] != size:
        raise InvalidInputError(
            f"{name} has shape {v.shape}; expected ({size},): one value per joint (dof = {size})"
            if size
            else f"{name} has shape {v.shape}; expected ({size},)"
        )
    if not np.isfinite(v).all():
        bad = int(np.flatnonzero(~np.isfinite(v))[0])
        raise InvalidInputError(f"{name}[{bad}] is {v[bad]}: values must be finite")
    return v


def check_backend(backend) -> str:
    """``backend`` if it is "onepass" or "kdl"; InvalidInputError otherwise."""
    if backend not in ("onepass", "kdl"):
        raise InvalidInputError(f"backend = {backend!r}: accepted are 'onepass' and 'kdl'")
    return backend


class Robot:
    """A serial kinematic chain from ``base`` to ``tip`` of a URDF model.

    Immutable and safe to share between threads. Joint values are in radians
    (revolute) or metres (prismatic); positions in metres, in the base frame.
    Made by :meth:`from_urdf`, :meth:`from_urdf_file`, :meth:`from_urdf_string`
    or :func:`load_robot` (the constructor takes the native core's robot).
    """

    __slots__ = ("_core", "_xml", "_source")

    def __init__(self, core: _core.Robot, xml: bytes, source: str | None = None):
        object.__setattr__(self, "_core", core)
        object.__setattr__(self, "_xml", xml)
        object.__setattr__(self, "_source", source)

    def __setattr__(self, name, value):
        raise AttributeError(f"Robot is immutable: cannot set {name!r}")

    def __reduce__(self):
        # Pickles as the URDF text it was built from (never the file name, whose file may have
        # changed since), so it travels to process pools and Dask workers as the same arm.
        return (_rebuild, (self._xml, self.base, self.tip, self.source))

    @classmethod
    def from_urdf(cls, urdf: str | os.PathLike, base: str, tip: str) -> "Robot":
        """Load the chain ``base`` → ``tip`` from a URDF file or URDF XML text.

        A ``pathlib.Path`` (any os.PathLike) is a file. A str is XML when it starts,
        after whitespace and an optional byte-order mark, with "<", and a file path
        otherwise. :meth:`from_urdf_file` and :meth:`from_urdf_string` say which
        without guessing.

        Parameters
        ----------
        urdf : str or os.PathLike
            A URDF file or URDF XML text.
        base, tip : str
            Names of the chain's first and last links.

        Returns
        -------
        Robot
        """
        if isinstance(urdf, str) and _without_bom(urdf).startswith("<"):
            return cls.from_urdf_string(urdf, base, tip)
        if not isinstance(urdf, (str, os.PathLike)):
            raise InvalidInputError(f"urdf must be a file path or URDF XML text, not {type(urdf).__name__}")
        return cls.from_urdf_file(urdf, base, tip)

    @classmethod
    def from_urdf_file(cls, path: str | bytes | os.PathLike, base: str, tip: str) -> "Robot":
        """Load the chain ``base`` → ``tip`` from the URDF file at ``path``.

        The file is read once: the robot (and its pickles) keep that text, whatever
        becomes of the file.

        Parameters
        ----------
        path : str, bytes or os.PathLike
            The URDF file.
        base, tip : str
            Names of the chain's first and last links.

        Returns
        -------
        Robot
        """
        _check_links(base, tip)
        if not isinstance(path, (str, bytes, os.PathLike)):
            raise InvalidInputError(
                f"path must be a file path (str or os.PathLike), not {type(path).__name__}"
            )
        # bytes: a path that is not valid UTF-8 still reaches the file system as it is
        raw = os.fsencode(path)
        shown = os.fsdecode(raw)
        if b"\0" in raw:  # the C library would stop at it and open another file
            raise InvalidInputError(f"URDF path {shown!r}: path contains a NUL byte")
        if not os.path.isfile(raw):  # also keeps a FIFO from blocking the read
            raise URDFNotFoundError(f"URDF file {shown!r} does not exist or is not a regular file")
        try:
            with open(raw, "rb") as fh:
                xml = fh.read()
        except OSError as exc:
            raise URDFNotFoundError(f"URDF file {shown!r} cannot be read: {exc.strerror}") from None
        try:
            return cls._parse(xml, base, tip, shown)
        except URDFError as exc:
            raise URDFError(f"URDF file {shown!r}: {exc}") from None

    @classmethod
    def from_urdf_string(cls, xml: str, base: str, tip: str) -> "Robot":
        """Load the chain ``base`` → ``tip`` from URDF XML text.

        A leading byte-order mark is dropped.

        Parameters
        ----------
        xml : str
            URDF XML text.
        base, tip : str
            Names of the chain's first and last links.

        Returns
        -------
        Robot
        """
        _check_links(base, tip)
        if not isinstance(xml, str):
            raise InvalidInputError(
                f"xml must be URDF XML text (str), not {type(xml).__name__}; "
                f"for a file use Robot.from_urdf_file"
            )
        if not xml.lstrip("\ufeff \t\r\n").startswith("<") and "\n" not in xml and os.path.isfile(xml):
            raise InvalidInputError(
                f"xml = {xml!r} is a file's name, not URDF XML text: use Robot.from_urdf_file({xml!r}, ...)"
            )
        try:  # surrogateescape: text decoded that way goes back to its own bytes
            data = xml.encode("utf-8", "surrogateescape")
        except UnicodeEncodeError as exc:
            raise InvalidInputError(f"xml is not valid text: {exc}") from None
        return cls._parse(data, base, tip, None)

    @classmethod
    def _parse(cls, xml: bytes, base: str, tip: str, source: str | None) -> "Robot":
        # urdfdom accepts a byte-order mark only at the very start: drop it and what precedes it
        head = xml.lstrip()
        if head.startswith(codecs.BOM_UTF8):
            xml = head[len(codecs.BOM_UTF8) :]
        return cls(_core.Robot.from_urdf_string(xml, base, tip), xml, source)

    @property
    def dof(self) -> int:
        """Number of movable joints (n)."""
        return self._core.dof

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Movable joints' names, base to tip."""
        return tuple(self._core.joint_names)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (rad or m), -inf for continuous joints."""
        return self._core.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (rad or m), +inf for continuous joints."""
        return self._core.upper

    @property
    def max_velocity(self) -> np.ndarray:
        """Joint speed limits from the URDF's ``<limit velocity=…>`` (rad/s or m/s).

        +inf where the URDF gives none.
        """
        return self._core.max_velocity

    @property
    def base(self) -> str:
        """Name of the chain's base link (its frame is the base frame)."""
        return self._core.base

    @property
    def tip(self) -> str:
        """Name of the chain's tip link (the end effector's frame)."""
        return self._core.tip

    @property
    def source(self) -> str | None:
        """The URDF file path it was loaded from, or None when loaded from an XML string.

        Information only: the robot never reads it again.
        """
        return self._source

    def pose(self, q, backend: str = "onepass") -> np.ndarray:
        """Tip frame in the base frame.

        Parameters
        ----------
        q : array_like, shape (dof,)
            Joint values (rad or m).
        backend : {"onepass", "kdl"}
            Kinematics by taylorik's one-pass solver or by KDL's solvers (the reference).

        Returns
        -------
        numpy.ndarray, shape (4, 4)
            Homogeneous matrix: rotation and the tip position (m).
        """
        return self._core.pose(as_vector(q, self.dof, "q"), check_backend(backend))

    def position(self, q) -> np.ndarray:
        """Tip position in the base frame.

        Parameters
        ----------
        q : array_like, shape (dof,)
            Joint values (rad or m).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Position (m).
        """
        return self.pose(q)[:3, 3].copy()

    def jacobian(self, q, backend: str = "onepass") -> np.ndarray:
        """Geometric Jacobian at ``q``.

        Rows vx vy vz wx wy wz in the base frame, reference point at the tip origin
        (KDL's convention).

        Parameters
        ----------
        q : array_like, shape (dof,)
            Joint values (rad or m).
        backend : {"onepass", "kdl"}
            Kinematics by taylorik's one-pass solver or by KDL's solvers (the reference).

        Returns
        -------
        numpy.ndarray, shape (6, dof)
            Linear rows in m/rad (m/m for a prismatic joint), angular rows in rad/rad.
        """
        return self._core.jacobian(as_vector(q, self.dof, "q"), check_backend(backend))

    def link_positions(self, q) -> np.ndarray:
        """Origins of the base and of every link frame along the chain: the arm as a stick figure.

        Parameters
        ----------
        q : array_like, shape (dof,)
            Joint values (rad or m).

        Returns
        -------
        numpy.ndarray, shape (segments + 1, 3)
            Positions in the base frame (m).
        """
        return self._core.link_positions(as_vector(q, self.dof, "q"))

    def is_planar(self, q) -> bool:
        """Whether the tip can move only in the base x-y plane at ``q``, as for a planar arm.

        True when rows vz, wx, wy of the Jacobian vanish.

        Parameters
        ----------
        q : array_like, shape (dof,)
            Joint values (rad or m).

        Returns
        -------
        bool
        """
        J = self.jacobian(q)
        return bool((np.abs(J[2:5]) < 1e-12).all())

    def with_tool(self, xyz, rpy=(0.0, 0.0, 0.0), name: str = "tool") -> "Robot":
        """The arm with a tool: a link fixed to the tip, which becomes the new tip.

        A welding torch or spray gun moves the point the task tracks off the last
        joint's axis; on an arm whose tip is the wrist centre (the PUMA560's) that is
        what makes a position task use the wrist joints at all. The new robot keeps the
        URDF text with the added link and fixed joint (it pickles as that text).

        Parameters
        ----------
        xyz : array_like, shape (3,)
            The tool point's offset from the tip (m), in the tip frame, as a URDF
            ``<origin xyz>`` has it.
        rpy : array_like, shape (3,)
            The tool frame's roll, pitch and yaw about the tip frame's fixed x, y, z
            axes (rad), as a URDF ``<origin rpy>``.
        name : str
            The new link's name (its fixed joint is ``name + "_joint"``); neither may
            exist in the URDF.

        Returns
        -------
        Robot
            The same chain from the same base, with ``tip == name``.
        """
        from .paths import _point

        offset, angles = _point(xyz, "xyz"), _point(rpy, "rpy", "roll, pitch, yaw in rad")
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"name must be a non-empty link name (str), not {name!r}")
        text = self._xml if isinstance(self._xml, bytes) else self._xml.encode("utf-8", "surrogateescape")
        end, taken = _root_end(text)
        joint = f"{name}_joint"
        for label in (name, joint):
            if label in taken:
                raise InvalidInputError(
                    f"name = {name!r}: the URDF already has a link or joint named {label!r}; choose another"
                )
        added = (
            f"<link name={quoteattr(name)}/>"
            f'<joint name={quoteattr(joint)} type="fixed"><parent link={quoteattr(self.tip)}/>'
            f'<child link={quoteattr(name)}/><origin xyz="{" ".join(map(repr, offset.tolist()))}" '
            f'rpy="{" ".join(map(repr, angles.tolist()))}"/></joint>'
        ).encode("utf-8")
        xml = text[:end] + added + text[end:]
        # source None: the text is no longer the file's (re-reading that file drops the tool)
        return Robot(_core.Robot.from_urdf_string(xml, self.base, name), xml, None)

    def __repr__(self) -> str:
        src = f", source={self.source!r}" if self.source else ""
        return f"Robot(base={self.base!r}, tip={self.tip!r}, dof={self.dof}{src})"


def _root_end(xml: bytes) -> tuple[int, set[str]]:
    """Byte offset of the root element's end tag, and the names of the links and joints.

    By expat without namespace processing, as urdfdom's TinyXML reads the text: a prefix
    without its declaration is no error, and a tag is matched by its local name.
    """
    parser = expat.ParserCreate()
    depth, end, names = 0, None, set()

    def start(tag, attrs):
        nonlocal depth
        if tag.rpartition(":")[2] in ("link", "joint") and "name" in attrs:
            names.add(attrs["name"])
        depth += 1

    def stop(tag):
        nonlocal depth, end
        depth -= 1
        if depth == 0:
            end = parser.CurrentByteIndex  # where the end tag starts

    parser.StartElementHandler, parser.EndElementHandler = start, stop
    try:
        parser.Parse(xml, True)
    except expat.ExpatError as exc:
        raise URDFError(f"the robot's URDF text does not parse as XML: {exc}") from None
    if end is None or not xml.startswith(b"</", end):
        raise URDFError("the robot's URDF has no root element with an end tag to add the tool before")
    return end, names


def _check_links(base, tip) -> None:
    for value, name in ((base, "base"), (tip, "tip")):
        if not isinstance(value, str):
            raise InvalidInputError(f"{name} must be a link name (str), not {type(value).__name__}")


def _without_bom(text: str) -> str:
    """``text`` without leading whitespace and a byte-order mark among it."""
    head = text.lstrip()
    return head[1:].lstrip() if head.startswith("\ufeff") else head


def _rebuild(xml: bytes | str, base: str, tip: str, source: str | None) -> Robot:
    # From the pickled text only: the file at ``source`` may hold another arm by now.
    # (str: a pickle from an older taylorik.)
    return Robot(_core.Robot.from_urdf_string(xml, base, tip), xml, source)


def load_robot(name: str) -> Robot:
    """One of the bundled arms.

    ``"planar5"``, ``"puma560"``, ``"ur5"`` (6-DOF and fewer), or the 7-DOF
    ``"panda"`` (Franka Emika Panda, base panda_link0, tip the flange panda_link8)
    and ``"iiwa14"`` (KUKA LBR iiwa 14 R820, base the mounting flange iiwa_link_0,
    tip the media flange iiwa_link_ee). Each URDF's header gives its parameters,
    frames and sources.

    Parameters
    ----------
    name : str
        A key of :data:`BUNDLED_ROBOTS`.

    Returns
    -------
    Robot
    """
    if name not in BUNDLED_ROBOTS:
        raise InvalidInputError(f"robot {name!r} is not bundled; choose one of {', '.join(BUNDLED_ROBOTS)}")
    file, base, tip = BUNDLED_ROBOTS[name]
    path = resources.files("taylorik") / "urdf" / file
    return Robot.from_urdf_file(str(path), base, tip)
