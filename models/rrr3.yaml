# Planar 3-RRR parallel robot of the seed report (shared/seed, §5, Figure 8), as corrected in
# SEED_NOTES.md ("Parallel robot"). Units: mm, rad. Every number says where it comes from.
#
# Frame: base vertex PB1 = (0, 0); PB2 = (r_base sqrt(3), 0), PB3 = (r_base sqrt(3)/2, 3 r_base/2)
# (seed eq. 32-34). Leg i: actuated joint at PB_i, proximal link S to the elbow M_i, distal
# link L to the platform vertex PP_i = C + R(a) (C->PP_i), with
# C->PP_i = -r_platform (cos(pi/6 + 2 pi (i-1)/3), sin(pi/6 + 2 pi (i-1)/3)) (SEED_NOTES.md,
# replacing the mis-bracketed eq. 37-38).
name: rrr3
kind: planar_3rrr
proximal: 170.0      # S = 170 mm, proximal (actuated) link PB_i -> M_i (seed §5.1, Figure 8 list)
distal: 130.0        # L = 130 mm, distal link M_i -> PP_i (seed §5.1, Figure 8 list)
r_base: 290.0        # r_base = 290 mm, centroid B -> base vertex PB_i (seed §5.1; Listing 5 line 3)
r_platform: 130.0    # r_plat = 130 mm, platform centre C -> vertex PP_i (seed §5.1; Listing 5 line 5)
