// Everything a C++ user of taylorik needs.
#pragma once

#include "taylorik/errors.hpp"
#include "taylorik/formula.hpp"
#include "taylorik/options.hpp"
#include "taylorik/plan.hpp"
#include "taylorik/robot.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/task.hpp"
#include "taylorik/tasks/pose.hpp"
#include "taylorik/tasks/position.hpp"
#include "taylorik/workspace.hpp"
