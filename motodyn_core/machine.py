"""One machine behind every corrected model: mass, centre of gravity and wheel radii from the bodies.

The thesis describes its Ducati 848 twice (docs/MODEL.md 7.1): chapter 1 as a 260 kg point
with its centre of gravity 0.461 m high on 0.316 m wheels, chapter 2 (Table 9, Sharp's 1971
standard machine) as a 217.5 kg rear frame with rider and a 30.7 kg front frame on 0.305 m
wheels. The corrected models all use the second description, completed here: the total mass
is M_r + M_f, the centre of gravity the mass-weighted mean of the two frames' centres, and the
wheel radii those of the tyre size codes (thesis 1.1). The as-published models read the
chapter values in :class:`motodyn_core.setup.Published` instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .tyre import parse_tyre_code

__all__ = ["MassProperties", "mass_properties", "front_frame_centre", "RigidBody", "rectilinear_body"]


@dataclass(frozen=True)
class MassProperties:
    """The consistent machine of a setup (docs/MODEL.md 7.1), SI.

    Attributes
    ----------
    mass : float
        M_r + M_f, motorcycle with rider. [kg]
    cg_from_rear : float
        b: combined centre of gravity ahead of the rear contact point. [m]
    cg_height : float
        h: combined centre of gravity above the ground. [m]
    rear_mass, front_mass : float
        M_r (rear frame with rider) and M_f (front assembly). [kg]
    front_centre_x, front_centre_z : float
        Front assembly's centre at zero steer: ahead of the rear contact, above the ground. [m]
    front_wheel_radius, rear_wheel_radius : float
        From the tyre size codes (thesis 1.1, tire.m). [m]
    roll_inertia, yaw_inertia : float
        Whole machine about axes through its combined centre, parallel to the rear frame's x
        (forward) and z axes, the front assembly rigid at zero steer. [kg m^2]
    product_inertia : float
        The same machine's product of inertia, in the sign convention of
        ``chassis.rear_product_inertia`` (the integral of x z dm with z down, Sharp 1971). [kg m^2]
    """

    mass: float
    cg_from_rear: float
    cg_height: float
    rear_mass: float
    front_mass: float
    front_centre_x: float
    front_centre_z: float
    front_wheel_radius: float
    rear_wheel_radius: float
    roll_inertia: float
    yaw_inertia: float
    product_inertia: float


def front_frame_centre(chassis, wheelbase: float, steer=0.0):
    """Centre of the front assembly in the rear frame's axes, for a steering angle.

    The centre lies ``front_cg_offset`` (e) ahead of the steering axis, measured perpendicular
    to it from the axis point at height ``front_cg_height`` (h_f); the axis meets the ground
    the trail a ahead of the front contact, tilted back by the caster epsilon. Steering
    turns the offset about the axis.

    Parameters
    ----------
    chassis : Chassis
        The bodies (trail, caster, front_cg_offset, front_cg_height).
    wheelbase : float
        p. [m]
    steer : array_like
        Steering angle delta about the steering axis, positive to the left. [rad]

    Returns
    -------
    (x, y, z) : tuple of float or ndarray
        Forward of the rear contact, to the left, above the ground. [m]
    """
    d = np.asarray(steer, dtype=float)
    se, ce = math.sin(chassis.caster), math.cos(chassis.caster)
    e, hf = chassis.front_cg_offset, chassis.front_cg_height
    cd = np.cos(d)
    x = wheelbase + chassis.trail - hf * se / ce + e * ce * cd
    y = e * np.sin(d)
    z = hf + e * se * cd
    if d.ndim == 0:
        return float(x), float(y), float(z)
    return x, y, z


def mass_properties(setup) -> MassProperties:
    """The consistent machine of ``setup``: totals from the rear and front frames (docs/MODEL.md 7.1).

    Parameters
    ----------
    setup : Setup

    Returns
    -------
    MassProperties

    Notes
    -----
    b = (M_r b_r + M_f x_f) / m and h = (M_r h_r + M_f z_f) / m, with (x_f, z_f) from
    :func:`front_frame_centre` at zero steer. Inertias by the parallel-axis theorem; the front
    assembly's I_xf (perpendicular to the steering axis) and I_zf (along it) are turned by the
    caster into the rear frame's axes: I_xx = I_xf cos^2 eps + I_zf sin^2 eps, I_zz = I_xf
    sin^2 eps + I_zf cos^2 eps, and a product (I_xf - I_zf) sin eps cos eps.
    """
    c, p = setup.chassis, setup.vehicle.wheelbase
    xf, _, zf = front_frame_centre(c, p, 0.0)
    mr, mf = c.rear_mass, c.front_mass
    m = mr + mf
    b = (mr * c.rear_cg_from_rear + mf * xf) / m
    h = (mr * c.rear_cg_height + mf * zf) / m
    se, ce = math.sin(c.caster), math.cos(c.caster)
    dxr, dzr = c.rear_cg_from_rear - b, c.rear_cg_height - h
    dxf, dzf = xf - b, zf - h
    roll = (c.rear_roll_inertia + mr * dzr ** 2
            + c.front_roll_inertia * ce ** 2 + c.front_yaw_inertia * se ** 2 + mf * dzf ** 2)
    yaw = (c.rear_yaw_inertia + mr * dxr ** 2
           + c.front_roll_inertia * se ** 2 + c.front_yaw_inertia * ce ** 2 + mf * dxf ** 2)
    # z down in this convention: a centre above the combined one has a negative z offset.
    product = (c.rear_product_inertia - mr * dxr * dzr
               + (c.front_roll_inertia - c.front_yaw_inertia) * se * ce - mf * dxf * dzf)
    return MassProperties(
        mass=m, cg_from_rear=b, cg_height=h, rear_mass=mr, front_mass=mf,
        front_centre_x=xf, front_centre_z=zf,
        front_wheel_radius=parse_tyre_code(setup.tyres.front).radius,
        rear_wheel_radius=parse_tyre_code(setup.tyres.rear).radius,
        roll_inertia=roll, yaw_inertia=yaw, product_inertia=product)


@dataclass(frozen=True)
class RigidBody:
    """What the rectilinear models need of a machine: a point mass on two wheels.

    Attributes
    ----------
    mass : float [kg]
    cg_from_rear : float
        b, ahead of the rear contact. [m]
    cg_height : float
        h. [m]
    rolling_radius : float
        Rear wheel's rolling radius. [m]
    source : str
        ``"thesis chapter 1"`` (as published) or ``"consistent machine"`` (corrected).
    """

    mass: float
    cg_from_rear: float
    cg_height: float
    rolling_radius: float
    source: str


def rectilinear_body(setup, variant: str) -> RigidBody:
    """The machine the rectilinear models see: the thesis's Table 5 values, or the consistent machine.

    Parameters
    ----------
    setup : Setup
    variant : str
        ``"published"`` (thesis Table 5: :class:`~motodyn_core.setup.Published`) or
        ``"corrected"`` (:func:`mass_properties`).
    """
    if variant == "published":
        q = setup.published
        return RigidBody(q.mass, q.cg_from_rear, q.cg_height, q.rear_rolling_radius, "thesis chapter 1")
    mp = mass_properties(setup)
    return RigidBody(mp.mass, mp.cg_from_rear, mp.cg_height, mp.rear_wheel_radius, "consistent machine")
