/* hand.c: name tables and the structure of the two kinematic chains. */
#include "hand.h"
#include <string.h>

const char *const hs_dof_name[DOF_COUNT + 1] = {"CMC_flex", "CMC_add",  "MP_flex",  "IP_flex", "MCP_flex",
                                                "MCP_add",  "PIP_flex", "DIP_flex", NULL};
const char *const hs_dof_short[DOF_COUNT + 1] = {"CMC_flex", "CMC_add", "MP",  "IP", "MCP",
                                                 "MCP_add",  "PIP",     "DIP", NULL};
const char *const hs_segment_name[SEG_COUNT + 1] = {"thumb_MC", "thumb_PP", "thumb_DP", "index_PP",
                                                    "index_MP", "index_DP", NULL};
const char *const hs_joint_name[JOINT_COUNT + 1] = {"CMC", "MP", "IP", "MCP", "PIP", "DIP", NULL};
const char *const hs_muscle_abbr[MUS_COUNT + 1] = {"FDP", "FDS", "EI",  "EDC", "PI1",  "DI1p", "FPL",  "FPB",
                                                   "EPL", "EPB", "APL", "APB", "AdPo", "AdPt", "DI1t", NULL};
const char *const hs_pad_name[PAD_COUNT + 1] = {"web", "TPP", "TDP", "IPP", "IMP", "IDP", NULL};
const char *const hs_passive_level_name[PASSIVE_LEVEL_COUNT + 1] = {"normal", "intermediate", "high", NULL};

static int lookup(const char *const *table, int n, const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < n; i++)
        if (strcmp(table[i], name) == 0) return i;
    return -1;
}

int hs_dof_from_name(const char *name)
{
    int i = lookup(hs_dof_name, DOF_COUNT, name);
    return i >= 0 ? i : lookup(hs_dof_short, DOF_COUNT, name);
}
int hs_segment_from_name(const char *name) { return lookup(hs_segment_name, SEG_COUNT, name); }
int hs_joint_from_name(const char *name) { return lookup(hs_joint_name, JOINT_COUNT, name); }
int hs_muscle_from_abbr(const char *abbr) { return lookup(hs_muscle_abbr, MUS_COUNT, abbr); }
int hs_pad_from_name(const char *name) { return lookup(hs_pad_name, PAD_COUNT, name); }
int hs_passive_level_from_name(const char *name) { return lookup(hs_passive_level_name, PASSIVE_LEVEL_COUNT, name); }

enum hs_digit hs_dof_digit(enum hs_dof d) { return d < DOF_MCP_FLEX ? DIGIT_THUMB : DIGIT_INDEX; }

enum hs_joint hs_dof_joint(enum hs_dof d)
{
    static const enum hs_joint map[DOF_COUNT] = {JOINT_CMC, JOINT_CMC, JOINT_MP,  JOINT_IP,
                                                 JOINT_MCP, JOINT_MCP, JOINT_PIP, JOINT_DIP};
    return map[d];
}

enum hs_dof hs_joint_first_dof(enum hs_joint j)
{
    static const enum hs_dof map[JOINT_COUNT] = {DOF_CMC_FLEX, DOF_MP_FLEX,  DOF_IP_FLEX,
                                                 DOF_MCP_FLEX, DOF_PIP_FLEX, DOF_DIP_FLEX};
    return map[j];
}

enum hs_segment hs_joint_segment(enum hs_joint j)
{
    static const enum hs_segment map[JOINT_COUNT] = {SEG_THUMB_MC, SEG_THUMB_PP, SEG_THUMB_DP,
                                                     SEG_INDEX_PP, SEG_INDEX_MP, SEG_INDEX_DP};
    return map[j];
}

enum hs_digit hs_segment_digit(enum hs_segment s) { return s < SEG_INDEX_PP ? DIGIT_THUMB : DIGIT_INDEX; }
