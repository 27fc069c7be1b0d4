/* hand.h: the names of things. Degrees of freedom, segments, muscles and pads are
 * addressed by enums with a count sentinel; their names appear only at the edges
 * (data loaders, command line, output), through the tables in hand.c.
 *
 * Sign convention (docs/model.md, "Frame and units"): flexion and adduction positive,
 * 0 rad = the straight reference posture. A positive generalised moment at a DoF
 * increases that DoF's angle (tests/test_dynamics.c proves it at every DoF). */
#ifndef HANDSIM_HAND_H
#define HANDSIM_HAND_H

enum hs_digit { DIGIT_THUMB, DIGIT_INDEX, DIGIT_COUNT };

/* The 8 DoFs. Each digit has 4, in the order of muscles/moment_arms.tsv's dof1..dof4. */
enum hs_dof {
    DOF_CMC_FLEX,
    DOF_CMC_ADD,
    DOF_MP_FLEX,
    DOF_IP_FLEX, /* thumb */
    DOF_MCP_FLEX,
    DOF_MCP_ADD,
    DOF_PIP_FLEX,
    DOF_DIP_FLEX, /* index */
    DOF_COUNT
};
#define DOFS_PER_DIGIT 4

/* The 6 moving segments, proximal to distal per digit. The palm is fixed (world). */
enum hs_segment { SEG_THUMB_MC, SEG_THUMB_PP, SEG_THUMB_DP, SEG_INDEX_PP, SEG_INDEX_MP, SEG_INDEX_DP, SEG_COUNT };

/* The 6 joints: universal (2 DoFs) at the thumb CMC and index MCP, hinges elsewhere. */
enum hs_joint { JOINT_CMC, JOINT_MP, JOINT_IP, JOINT_MCP, JOINT_PIP, JOINT_DIP, JOINT_COUNT };

/* The 15 muscle-tendon units, in the order of muscles/muscles.tsv. */
enum hs_muscle {
    MUS_FDP,
    MUS_FDS,
    MUS_EI,
    MUS_EDC,
    MUS_PI1,
    MUS_DI1P,
    MUS_FPL,
    MUS_FPB,
    MUS_EPL,
    MUS_EPB,
    MUS_APL,
    MUS_APB,
    MUS_ADPO,
    MUS_ADPT,
    MUS_DI1T,
    MUS_COUNT
};

/* The 6 pads of scenes/hand/pads.tsv. */
enum hs_pad { PAD_WEB, PAD_TPP, PAD_TDP, PAD_IPP, PAD_IMP, PAD_IDP, PAD_COUNT };

/* Passive joint moment levels (docs/model.md, "Passive joint moments"). */
enum hs_passive_level { PASSIVE_NORMAL, PASSIVE_INTERMEDIATE, PASSIVE_HIGH, PASSIVE_LEVEL_COUNT };

extern const char *const hs_dof_name[DOF_COUNT + 1]; /* "CMC_flex", ..., "DIP_flex" */
extern const char *const
    hs_dof_short[DOF_COUNT + 1]; /* results.tsv names: "CMC_flex" "CMC_add" "MP" "IP" "MCP" "MCP_add" "PIP" "DIP" */
extern const char *const hs_segment_name[SEG_COUNT + 1]; /* "thumb_MC", ... */
extern const char *const hs_joint_name[JOINT_COUNT + 1]; /* "CMC", ... */
extern const char *const hs_muscle_abbr[MUS_COUNT + 1];  /* "FDP", ... */
extern const char *const hs_pad_name[PAD_COUNT + 1];     /* "web", "TPP", ... */
extern const char *const hs_passive_level_name[PASSIVE_LEVEL_COUNT + 1];

/* Every name table ends with a NULL after its COUNT names, so it can serve as a NULL-terminated
 * list of allowed values. */
/* Name lookups: return the index, or -1 when the name is unknown (case-sensitive). */
int hs_dof_from_name(const char *name);
int hs_segment_from_name(const char *name);
int hs_joint_from_name(const char *name);
int hs_muscle_from_abbr(const char *abbr);
int hs_pad_from_name(const char *name);
int hs_passive_level_from_name(const char *name);

/* Structure of the chain: which digit a DoF, segment or muscle belongs to; the joint
 * that carries a DoF; the segment distal to a joint. */
enum hs_digit hs_dof_digit(enum hs_dof d);
enum hs_joint hs_dof_joint(enum hs_dof d);
enum hs_dof hs_joint_first_dof(enum hs_joint j);   /* flexion DoF of a joint (universal: then adduction) */
enum hs_segment hs_joint_segment(enum hs_joint j); /* the segment the joint moves */
enum hs_digit hs_segment_digit(enum hs_segment s);

#define HS_PI 3.14159265358979323846
#define HS_DEG (HS_PI / 180.0) /* rad per degree */
#define HS_G_M_PER_S2 9.80665  /* standard gravity */

#endif
