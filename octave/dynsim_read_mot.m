function S = dynsim_read_mot(path)
% DYNSIM_READ_MOT  Read a motion file (.mot) into a struct of column vectors.
%   S = dynsim_read_mot('data/kick.mot'): one field per column, field name = column name,
%   values in file units (degrees as written). Errors carry 'file:line:' as dynsim_run's.
  S = dynsim_mex('read_mot', path);
end
