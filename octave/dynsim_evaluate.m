function varargout = dynsim_evaluate(x, varargin)
% DYNSIM_EVALUATE  The objective of the excitation search, in-process (for fminsearch).
%   [x0, muscles, span] = dynsim_evaluate('init', PARAMS, TARGET, name, value, ...) prepares
%   it (options: 'muscles' {cell of names}, 'coords', 'weight_vel', 'effort', 'tolerance',
%   'failure_penalty_deg') and returns the muscle file's pulses x0 = [onset offset level ...]',
%   the muscle names and the time span [t0 t1] (s).
%   f = dynsim_evaluate(x) is the objective (deg) at x; any finite x is accepted (onset and
%   offset clipped to the span, level to [0, 1]). [f, info] also returns rms_deg,
%   rms_coord_deg, peak_deg, peak_time_s, rms_vel_deg_s, effort, failed, t_reached_s.
%   dynsim_evaluate(x, 1) uses the params' tolerance instead of the search tolerance.
%   dynsim_evaluate('close') frees it.
  if ischar(x)
    switch x
      case 'init'
        [varargout{1:max(nargout, 1)}] = dynsim_mex('evaluate_init', varargin{:});
      case 'close'
        dynsim_mex('evaluate_close');
      otherwise
        error('dynsim:DYN_ERR_BAD_ARG', 'dynsim_evaluate: expected x, ''init'' or ''close''');
    end
  else
    [varargout{1:max(nargout, 1)}] = dynsim_mex('evaluate', x, varargin{:});
  end
end
