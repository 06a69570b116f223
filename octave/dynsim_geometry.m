function [lmt, r, muscles, gencoords] = dynsim_geometry(jnt, msl, q)
% DYNSIM_GEOMETRY  Muscle-tendon lengths and moment arms at one pose.
%   [lmt, r, muscles, gencoords] = dynsim_geometry(JNT, MSL, q): q has one value per gencoord
%   (rad or m, model order); lmt (nmuscle x 1, m); r = -dL/dq (nmuscle x nq, m); muscles and
%   gencoords are cell arrays of the names in the order used.
  [lmt, r, muscles, gencoords] = dynsim_mex('geometry', jnt, msl, q);
end
