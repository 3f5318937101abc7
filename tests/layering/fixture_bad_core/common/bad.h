// Test fixture: a core header that includes Qt, which the layering check must reject.
#pragma once
#include <QString>
