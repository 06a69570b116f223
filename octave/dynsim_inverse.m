function tau = dynsim_inverse(jnt, msl, q, qd, qdd)
% DYNSIM_INVERSE  Inverse dynamics on arrays: joint torques that reproduce a motion.
%   tau = dynsim_inverse(JNT, MSL, q, qd, qdd): q, qd, qdd are nframe x nq (rad, rad/s,
%   rad/s^2; one row per frame, gencoords in model order); tau is nframe x nq (N m or N), with
%   gravity and gencoord restraints, muscles off. MSL may be [].
  tau = dynsim_mex('inverse', jnt, msl, q, qd, qdd);
end
