function [S, info] = dynsim_run(params, varargin)
% DYNSIM_RUN  Run a params file as `dynsim run` does (same library call, same files written).
%   S = dynsim_run('data/params_inverse.txt') returns a struct with one column vector per output
%   column, field name = column name (time, hip_flexion, hip_flexion_torque, ...; file units:
%   degrees, N m, N). [S, info] = dynsim_run(...) also returns info.inverse, info.nrow,
%   info.output_motion, info.output_kinetics, info.rhs_evaluations, info.wall_s, info.columns.
%   Options (name, value): 'output_dir', 'model_jnt', 'muscle_file', 'torque_file',
%   'integrator' ('cvode', 'rk_merson', 'cpodes'), 'tolerance', 'lowpass' (0 GCV, 1
%   Butterworth), 'no_muscles' (0/1), 'muscle_law' ('simm4', 'thelen2003').
%   Errors: identifier dynsim:DYN_ERR_..., message 'file:line: expected X, found Y'.
  [S, info] = dynsim_mex('run', params, varargin{:});
end
