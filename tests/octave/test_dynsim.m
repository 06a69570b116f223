% test_dynsim.m -- the Octave/MATLAB MEX interface against the C API (tests/python/c_reference.c,
% %.17g JSON parsed with str2double, which rounds correctly; jsondecode does not).
% Same library call, same inputs: results must be identical (==). Run by tests/octave/run.sh.
1;
function v = ref_num(txt, key)
  tok = regexp(txt, ['"' key '": \[([^\]]*)\]'], 'tokens', 'once');
  v = str2double(strsplit(tok{1}, ', '))';
end
function c = ref_str(txt, key)
  tok = regexp(txt, ['"' key '": \[([^\]]*)\]'], 'tokens', 'once');
  c = regexp(tok{1}, '"([^"]*)"', 'tokens');
  c = cellfun(@(x) x{1}, c, 'UniformOutput', false);
end
function check(ok, what)
  global nchecks nfail
  nchecks = nchecks + 1;
  if ~ok
    nfail = nfail + 1;
    printf('FAIL: %s\n', what);
  end
end
function e = error_of(f)
  e = [];
  try
    f();
  catch err
    e = err;
  end
end

global nchecks nfail
nchecks = 0; nfail = 0;
addpath(getenv('DYN_OCTAVE_DIR'));
txt = fileread(getenv('DYN_REF_JSON'));
jnt = 'models/kick/kick.jnt'; msl = 'data/kick_nominal.msl';

% ---- dynsim_run: one field per column, the C run's numbers ----------------------------------
out = fullfile(getenv('DYN_TMP'), 'oct'); mkdir(out);
for run = {'inverse', 'forward'}
  [S, info] = dynsim_run(['data/params_' run{1} '.txt'], 'output_dir', out);
  cols = ref_str(txt, [run{1} '_columns']);
  data = reshape(ref_num(txt, [run{1} '_data']), numel(cols), [])';
  check(isequal(fieldnames(S)', cols), [run{1} ': field names = column names']);
  same = true;
  for c = 1:numel(cols)
    same = same && isequal(S.(cols{c}), data(:, c));
  end
  check(same, [run{1} ': columns identical to the C run']);
  check(info.inverse == strcmp(run{1}, 'inverse') && exist(info.output_motion, 'file') == 2, ...
        [run{1} ': info and output file']);
end

% ---- dynsim_inverse on the inverse run's q, q', q'' (deg -> rad as c_reference does) --------
S = dynsim_run('data/params_inverse.txt', 'output_dir', out);
q = [S.hip_flexion S.knee_flexion] * pi / 180;
qd = [S.hip_flexion_vel S.knee_flexion_vel] * pi / 180;
qdd = [S.hip_flexion_acc S.knee_flexion_acc] * pi / 180;
tau = dynsim_inverse(jnt, [], q, qd, qdd);
check(isequal(tau, reshape(ref_num(txt, 'arrays_tau'), 2, [])'), 'inverse: identical to C arrays');
% the C torques of the inverse run (from its own rad splines, not the deg output): to
% round-off of the deg -> rad conversion, 1e-12 of the peak torque
Ctau = [S.hip_flexion_torque S.knee_flexion_torque];
rel = max(abs(tau(:) - Ctau(:))) / max(abs(Ctau(:)));
printf('inverse torques: max |dynsim_inverse - C run| / max |tau| = %.3g\n', rel);
check(rel <= 1e-12, 'inverse: C run torques to 1e-12 relative');

% ---- dynsim_geometry ------------------------------------------------------------------------
[lmt, r, names] = dynsim_geometry(jnt, msl, ref_num(txt, 'geometry_q'));
check(isequal(lmt, ref_num(txt, 'geometry_lmt')), 'geometry: lengths identical');
check(isequal(r, reshape(ref_num(txt, 'geometry_r'), 2, [])'), 'geometry: moment arms identical');
check(strcmp(names{1}, 'rect_fem') && numel(names) == numel(lmt), 'geometry: muscle names');

% ---- dynsim_simulate: the README example, then the excitation forms -------------------------
R = dynsim_simulate(jnt, msl, ref_num(txt, 'sim_q0'), [], 0.4, 0.01);
qs = reshape(ref_num(txt, 'sim_q'), 2, [])';
check(numel(R.time) == 41 && isequal([R.hip_flexion(2:end) R.knee_flexion(2:end)], qs), ...
      'simulate: identical to the C README example');
g = 'data/kick_guess.msl'; q0 = [-10 70] * pi / 180;
p = struct('rect_fem', [0.1 0.3 0.8], 'med_gas', [0.0 0.2 0.5]);
A = dynsim_simulate(jnt, g, q0, [0 0], 0.3, 0.01, p);
% the same pulses as a function handle (e = level on [onset, offset)): identical inputs
B = dynsim_simulate(jnt, g, q0, [0 0], 0.3, 0.01, ...
                    @(t) [0.8 * (t >= 0.1 && t < 0.3), 0, 0.5 * (t < 0.2), 0, 0, 0, 0]);
check(isequal(A.knee_flexion, B.knee_flexion) && isequal(A.rect_fem_act, B.rect_fem_act), ...
      'simulate: pulses == function handle');
% a constant excitation matrix [t e1..e7] (two rows, linear between) == the constant handle
E = [0 0.3 0 0 0 0 0 0; 1 0.3 0 0 0 0 0 0];
C1 = dynsim_simulate(jnt, g, q0, [0 0], 0.2, 0.01, E);
C2 = dynsim_simulate(jnt, g, q0, [0 0], 0.2, 0.01, @(t) [0.3 0 0 0 0 0 0]);
check(isequal(C1.hip_flexion, C2.hip_flexion), 'simulate: matrix == function handle');
check(abs(C1.hip_flexion(end) - C1.hip_flexion(1)) > 1e-3, 'simulate: the leg moves');

% ---- dynsim_evaluate: the C objective at the muscle file's pulses ---------------------------
[x0, mus, span] = dynsim_evaluate('init', 'data/params_forward.txt', 'data/kick.mot');
check(isequal(x0, ref_num(txt, 'opt_x')) && numel(mus) == 3 && isequal(span, [0 1]), ...
      'evaluate: x0, muscles, span');
[f, info] = dynsim_evaluate(x0);
ev = ref_num(txt, 'opt_eval');
check(f == ev(1) && info.rms_deg == ev(2) && info.t_reached_s == ev(3), ...
      'evaluate: identical to C');
dynsim_evaluate('close');
e = error_of(@() dynsim_evaluate(x0));
check(~isempty(e) && strcmp(e.identifier, 'dynsim:DYN_ERR_BAD_ARG'), 'evaluate after close');

% ---- errors carry file and line -------------------------------------------------------------
bad = fullfile(getenv('DYN_TMP'), 'bad.jnt');
L = strsplit(fileread(jnt), "\n", 'CollapseDelimiters', false); L{34} = 'mass heavy';   % line 34: the patella's mass
fid = fopen(bad, 'w'); fprintf(fid, '%s\n', L{:}); fclose(fid);
e = error_of(@() dynsim_geometry(bad, msl, [0 0]));
check(~isempty(e) && strncmp(e.message, [bad ':34: '], numel(bad) + 5) && ...
      any(strcmp(e.identifier, {'dynsim:DYN_ERR_PARSE', 'dynsim:DYN_ERR_VALUE'})), ...
      'error: joint file line 34 in message, code in identifier');
if ~isempty(e), printf('error message: %s (%s)\n', e.message, e.identifier); end
e = error_of(@() dynsim_run('data/no_such_params.txt'));
check(~isempty(e) && strcmp(e.identifier, 'dynsim:DYN_ERR_IO') && ...
      strncmp(e.message, 'data/no_such_params.txt: ', 25), 'error: missing params file');
e = error_of(@() dynsim_simulate(jnt, g, q0, [0 0], 0.3, 0.01, @(t) error('boom at %g', t)));
check(~isempty(e) && strcmp(e.identifier, 'dynsim:DYN_ERR_CALLBACK') && ...
      ~isempty(strfind(e.message, 'boom at 0')), 'error: excitation handle message kept');
e = error_of(@() dynsim_inverse(jnt, [], q, qd(1:3, :), qdd));
check(~isempty(e) && strcmp(e.identifier, 'dynsim:DYN_ERR_BAD_ARG'), 'error: shapes');

printf('%d passed, %d failed\n', nchecks - nfail, nfail);
if nfail > 0 || nchecks == 0
  exit(1);
end
