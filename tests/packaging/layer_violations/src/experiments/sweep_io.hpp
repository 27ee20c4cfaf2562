// A private header of the experiments layer.
#pragma once
