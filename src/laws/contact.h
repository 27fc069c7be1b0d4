/* contact.h: analytic contact geometry between the hand's segments and the objects
 * (docs/model.md, "Finger pads", "Friction" and "Contact geometry", "Objects and tasks"). Pure: no ODE, no
 * libccd, no globals, no I/O. SI units (m, m/s, rad/s); vectors in one common frame.
 *
 * Why analytic: every shape here is a segment swept by a radius (capsule, cylinder side,
 * line), a sphere, or a plane, whose distances have closed forms that are smooth in the
 * poses. The pad law is exponential in the depth (b up to 17 per cm), so a depth that
 * jitters by a few micrometres between steps, as GJK/EPA depths on polytope approximations
 * do, becomes force noise; a closed form has none and is also exact and cheap.
 *
 * Convention, for every function: the first shape belongs to the hand segment, the second is
 * the object (or another body). depth_m > 0 is overlap; normal is the unit vector from the
 * object toward the segment, i.e. the direction of the normal force on the segment; point is
 * where the force acts, midway between the two surfaces along the normal; seg_param is the
 * position of the contact along the segment's axis, 0 at its first end, 1 at its second.
 * The geometry is filled also when not touching (depth <= 0 then), so a caller can see how
 * far apart the shapes are. */
#ifndef HANDSIM_CONTACT_H
#define HANDSIM_CONTACT_H

struct contact_geom {
    int touching;     /* 1 when depth_m > 0 (and, for a sector, inside its cone) */
    double depth_m;   /* penetration, m, > 0 = overlap */
    double normal[3]; /* unit, from the object toward the segment */
    double point[3];  /* application point, m: midpoint between the surfaces */
    double seg_param; /* 0..1 along the segment axis (0 for a sphere) */
};

/* Closest points between segments p0-p1 and q0-q1: p = p0 + s (p1 - p0), q = q0 + t (q1 - q0),
 * s, t in [0, 1]. Parallel (and nearly parallel) segments have a whole interval of closest
 * pairs; we return the middle of their overlap, so the point does not jump to one end. */
struct segment_closest {
    double s, t;       /* parameters on each segment, 0..1 */
    double p[3], q[3]; /* the closest points, m */
    double dist_m;     /* |p - q| */
};
struct segment_closest contact_closest_segments(const double p0[3], const double p1[3], const double q0[3],
                                                const double q1[3]);

/* Capsule (axis a0-a1, radius ra) against the side of a cylinder (axis c0-c1, radius rc).
 * The closest point on the cylinder axis is clamped to c0-c1, so beyond an end the cylinder
 * behaves like a hemispherical cap (it is treated as a capsule): flat end caps are
 * approximated by the clamped side. Grasped objects are long and touched on their sides. */
struct contact_geom contact_capsule_cylinder(const double a0[3], const double a1[3], double ra_m, const double c0[3],
                                             const double c1[3], double rc_m);

/* A line segment (the web space, radius 0) against a cylinder's side: the capsule case
 * with ra = 0. */
struct contact_geom contact_line_cylinder(const double a0[3], const double a1[3], const double c0[3],
                                          const double c1[3], double rc_m);

/* Capsule against the plane through plane_point with unit normal plane_n (pointing out of the
 * solid into free space). The deepest point of the capsule is its axis end nearest the plane;
 * when the axis is parallel to the plane the depth is the same all along and the point is the
 * axis midpoint. The depth is continuous; the point moves to the midpoint only at exact
 * parallelism (which a moving phalanx crosses, not dwells in). */
struct contact_geom contact_capsule_plane(const double a0[3], const double a1[3], double ra_m,
                                          const double plane_point[3], const double plane_n[3]);

/* Sphere (centre, radius) against a plane (as above). seg_param = 0. */
struct contact_geom contact_sphere_plane(const double centre[3], double radius_m, const double plane_point[3],
                                         const double plane_n[3]);

/* Sphere against a cylinder's side (as contact_capsule_cylinder). seg_param = 0. */
struct contact_geom contact_sphere_cylinder(const double centre[3], double radius_m, const double c0[3],
                                            const double c1[3], double rc_m);

/* A spherical-sector pad (the thumb distal phalanx in lateral pinch, docs/model.md): only the
 * part of the sphere whose directions from the centre lie within half_angle of the unit
 * vector axis is pad. g is a sphere contact (from the two functions above); the deepest point
 * of the sphere lies along -normal from the centre, and the contact is kept only when that
 * direction is inside the cone: dot(-normal, axis) >= cos(half_angle). Otherwise touching = 0
 * (the rest of the sphere is not the phalanx's surface). The force switches off at the cone
 * edge; choose the half-angle so that tasks stay well inside it. */
void contact_restrict_sector(struct contact_geom *g, const double axis[3], double half_angle_rad);

/* How deep a cylinder standing along Z (axis point (cx, cy), radius rc, z from z0 to z1, flat ends)
 * reaches into the box lo..hi (axis-aligned): the shortest translation that separates them, > 0 when
 * they overlap, <= 0 (minus the gap) when they are apart; *axis (if not NULL) gets the palm-frame axis
 * of that shortest move (0 X, 1 Y, 2 Z). Both shapes are prisms along Z, so their overlap is the
 * product of the overlap of a disc with a rectangle in X-Y and of two intervals in Z, and the
 * shortest move is the smaller of the two:
 *   X-Y: the axis point outside the rectangle at distance d: rc - d; inside it, rc + (its distance to
 *        the nearest side), the disc having to clear that side entirely;
 *   Z:   min(z1, hi_z) - max(z0, lo_z), the intervals' overlap
 * (apart both ways, the gap is the hypotenuse of the two).
 * For boxes that are not bodies in the dynamics (the palm: env_palm_overlap), so no point or normal. */
double contact_box_zcylinder_depth(const double lo[3], const double hi[3], double cx, double cy, double rc_m, double z0,
                                   double z1, int *axis);

/* Relative motion at a contact. The segment's material point at `point` moves with v_seg_point (as the
 * joint rates give it, kin_point_velocity); the object's with v_obj + w_obj x (point - com_obj) (NULL
 * v_obj = the fixed world).
 *   rate_m_per_s = -(v_rel . normal)   (dd/dt, positive pressing in: the segment moves toward
 *                                       the object, against the normal that points at it)
 *   v_t_m_per_s  = v_rel - (v_rel . normal) normal   (of the segment relative to the object)
 * with v_rel = velocity of the segment's point minus that of the object's point. This is the
 * rate of the depth to first order; terms from the surfaces' curvature (the contact point
 * rolling along them) are neglected, as in every rigid-contact model. */
struct contact_motion {
    double rate_m_per_s;   /* dd/dt, > 0 pressing in */
    double v_t_m_per_s[3]; /* tangential velocity of the segment relative to the object */
};
struct contact_motion contact_point_relative_velocity(const double point[3], const double normal[3],
                                                      const double v_seg_point[3], const double com_obj[3],
                                                      const double v_obj[3], const double w_obj[3]);

#endif
