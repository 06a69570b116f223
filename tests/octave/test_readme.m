% test_readme.m -- README.md "From Octave/MATLAB": its ```matlab snippet, run from the
% repository root, prints the C run's peak hip torque, the C objective at the first guess
% (both from c_reference) and an error message that starts with file:line.
1;
function v = ref_num(txt, key)
  tok = regexp(txt, ['"' key '": \[([^\]]*)\]'], 'tokens', 'once');
  v = str2double(strsplit(tok{1}, ', '))';
end
readme = fileread('README.md');
sec = regexp(readme, '\n## From Octave/MATLAB\n(.*?)\n## ', 'tokens', 'once'){1};
code = regexp(sec, '```matlab\n(.*?)```', 'tokens', 'once'){1};
out = evalc(code);
printf('%s', out);
txt = fileread(getenv('DYN_REF_JSON'));
cols = regexp(regexp(txt, '"inverse_columns": \[([^\]]*)\]', 'tokens', 'once'){1}, '"([^"]*)"', 'tokens');
cols = cellfun(@(x) x{1}, cols, 'UniformOutput', false);
d = reshape(ref_num(txt, 'inverse_data'), numel(cols), [])';
tau = d(:, strcmp(cols, 'hip_flexion_torque'));
ev = ref_num(txt, 'opt_eval');
lines = strsplit(strtrim(out), "\n");
ok = [strcmp(lines{1}, sprintf('peak hip torque %.1f N m', max(abs(tau)))), ...
      strcmp(lines{2}, sprintf('objective at the first guess %.2f deg', ev(1))), ...
      strncmp(lines{end}, 'data/kick.mot:1: expected ', 26), exist('lmt', 'var') == 1];
printf('%d passed, %d failed\n', sum(ok), sum(~ok));
if ~all(ok), exit(1); end
