// Everything a C++ user of taylorik needs.
#pragma once

#include "taylorik/errors.hpp"
#include "taylorik/formula.hpp"
#include "taylorik/kinematics.hpp"
#include "taylorik/planner.hpp"
#include "taylorik/robot.hpp"
