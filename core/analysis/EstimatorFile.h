#pragma once

#include "analysis/AllanJob.h"
#include "analysis/DataSet.h"

#include "noise/EstimatorExport.h"

#include <string>

namespace imutester::analysis {

// The estimator's file (noise::formatExport: Kalibr, OpenVINS, VINS, ORB-SLAM3) of a data set's
// analysed channels (issue 25): the noise fits of its gyroscope and accelerometer axes in result
// reduced by axes, inflated and written with the source and date in the comment. What the
// window's File > Export for Estimators writes. Throws io::InputError naming the source when one
// of the two sensors has no fitted axis.
[[nodiscard]] std::string estimatorFile(const DataSet& data, const AllanJobResult& result,
                                        noise::ExportFormat format, noise::AxisReduction axes,
                                        double inflate, const std::string& date);

} // namespace imutester::analysis
