function S = dynsim_simulate(jnt, msl, q0, u0, t_end, dt, excitation)
% DYNSIM_SIMULATE  Forward simulation of a muscle-driven model.
%   S = dynsim_simulate(JNT, MSL, q0, u0, t_end, dt, excitation) steps by dt (s) to t_end and
%   returns a struct of column vectors, one row per step including the start: time, each
%   gencoord (rad), <q>_vel (rad/s), <muscle>_act, <muscle>_frc (N). q0, u0 (nq values, SI)
%   may be [] (model defaults, rest). excitation is one of
%     []                       the muscle file's excitations;
%     a struct of pulses       s.rect_fem = [onset_s offset_s level] (e = level on
%                              [onset, offset)), muscles not named get 0;
%     a matrix [t e1 ... eN]   one column per muscle (model order), linear in t, held outside;
%     a function handle        e = f(t), N values in [0, 1].
  if nargin < 7
    excitation = [];
  end
  S = dynsim_mex('simulate', jnt, msl, q0, u0, t_end, dt, excitation);
end
