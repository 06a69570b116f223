function [x, f, f0] = kick_lab(out_dir, max_evals)
% KICK_LAB  The 2003 kicking lab in Octave or MATLAB, over the dynsim MEX interface.
%   From the repository root, with the interface on the path:
%     addpath('build/octave'); addpath('examples');
%     kick_lab                 % outputs in lab_out_m/, fminsearch budget 600 evaluations
%     [x, f, f0] = kick_lab(dir, n)   % fminsearch's x, its objective and the start's (deg)
%   Moment arms of the model, inverse dynamics of the measured kick, the forward kick from the
%   first-guess excitations, the hip reaction load, and the lab's Matlab loop: fminsearch over
%   onset, offset and level of rect_fem, glut_max2 and med_gas, with the simulation called
%   in-process (dynsim_evaluate) instead of running simulation.exe for every guess.
  if nargin < 1, out_dir = 'lab_out_m'; end
  if nargin < 2, max_evals = 600; end
  if ~exist(out_dir, 'dir'), mkdir(out_dir); end
  jnt = 'models/kick/kick.jnt';

  % 1. moment arms at hip 0 deg, knee 60 deg
  [lmt, r, muscles] = dynsim_geometry(jnt, 'models/kick/kick.msl', [0 60] * pi / 180);
  fprintf('moment arms at hip 0, knee 60 deg (m):\n');
  for i = 1:numel(muscles)
    fprintf('  %-11s L = %.4f  r_hip = %+.4f  r_knee = %+.4f\n', muscles{i}, lmt(i), r(i, :));
  end

  % 2. inverse dynamics of the measured kick (exactly `dynsim run data/params_inverse.txt`)
  S = dynsim_run('data/params_inverse.txt', 'output_dir', out_dir);
  [~, k] = max(abs(S.hip_flexion_torque));
  fprintf('peak hip_flexion torque %.1f N m at t = %.2f s\n', S.hip_flexion_torque(k), S.time(k));
  [~, k] = max(abs(S.knee_flexion_torque));
  fprintf('peak knee_flexion torque %.1f N m at t = %.2f s\n', S.knee_flexion_torque(k), S.time(k));

  % 3. the forward kick from the first guess, and 4. its hip contact load
  F = dynsim_run('data/params_forward.txt', 'output_dir', out_dir);
  fprintf('first guess: peak hip contact load %.0f N\n', max(F.hip_reaction_net));

  % 5. fminsearch over the three lab muscles. The first guess has glut_max2 and med_gas off
  %    ([0 0 0]); fminsearch sizes its first simplex from x0, so they start from a neutral
  %    pulse (0.2 to 0.4 s at level 0.3) instead.
  lab = {'rect_fem', 'glut_max2', 'med_gas'};
  [x0, names, span] = dynsim_evaluate('init', 'data/params_forward.txt', 'data/kick.mot', ...
                                      'muscles', lab);
  for i = 1:numel(names)
    if all(x0(3 * i - 2:3 * i) == 0), x0(3 * i - 2:3 * i) = [0.2; 0.4; 0.3]; end
  end
  f0 = dynsim_evaluate(x0);
  opts = optimset('MaxFunEvals', max_evals, 'MaxIter', max_evals, 'Display', 'off');
  [x, f] = fminsearch(@dynsim_evaluate, x0, opts);
  [ffin, info] = dynsim_evaluate(x, 1);      % at the params' tolerance
  dynsim_evaluate('close');
  fprintf('fminsearch: objective %.3f -> %.3f deg (RMS %.2f deg at the final tolerance)\n', ...
          f0, f, info.rms_deg);
  pulses = struct();
  for i = 1:numel(names)
    p = x(3 * i - 2:3 * i)';
    p(1:2) = min(max(p(1:2), span(1)), span(2));   % as the objective clips them
    p(3) = min(max(p(3), 0), 1);
    pulses.(names{i}) = p;
    fprintf('  %-9s onset %.3f s  offset %.3f s  level %.2f\n', names{i}, p);
  end
  save('-ascii', fullfile(out_dir, 'fminsearch_x.txt'), 'x');

  % the optimized kick against the nominal one (the other muscles are off in kick_guess.msl)
  R = dynsim_simulate(jnt, 'data/kick_guess.msl', [-10 70] * pi / 180, [0 0], span(2), 0.01, ...
                      pulses);
  N = dynsim_read_mot('data/kick.mot');
  h = figure('visible', 'off');
  plot(R.time, R.hip_flexion * 180 / pi, R.time, R.knee_flexion * 180 / pi, ...
       N.time, N.hip_flexion, '--', N.time, N.knee_flexion, '--');
  legend('hip (fminsearch)', 'knee (fminsearch)', 'hip (nominal)', 'knee (nominal)');
  xlabel('time (s)'); ylabel('angle (deg)');
  if exist('OCTAVE_VERSION', 'builtin')
    print(h, '-dpngcairo', fullfile(out_dir, 'fminsearch_vs_nominal.png'));
  else
    print(h, '-dpng', fullfile(out_dir, 'fminsearch_vs_nominal.png'));
  end
  close(h);
  fprintf('outputs in %s/\n', out_dir);
end
