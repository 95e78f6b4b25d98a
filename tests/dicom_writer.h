#pragma once

// Writes DICOM CT slices through GDCM's ImageWriter, for the DICOM tests and the read
// benchmark: a series with chosen positions, orientation, InstanceNumber and rescale.

#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace volscene::testing {

/// One CT slice of int16 stored values.
struct DicomSlice {
  uint32_t columns = 4, rows = 3;
  std::vector<int16_t> stored;  // columns x rows, x fastest
  glm::dvec3 position{0.0};
  std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
  glm::dvec2 pixelSpacing{1.0};  // between rows, between columns (DICOM's order)
  double slope = 1.0, intercept = 0.0;
  int instanceNumber = 1;
  std::string seriesUid = "1.2.826.0.1.3680043.2.1125.1";
  /// Empty: explicit VR little endian; else a transfer syntax GDCM encodes.
  gdcm::TransferSyntax::TSType transferSyntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
};

/// Writes `slice` to `path`; false when GDCM refuses.
inline bool writeDicomSlice(const std::string& path, const DicomSlice& slice) {
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  image.SetNumberOfDimensions(2);
  image.SetDimension(0, slice.columns);
  image.SetDimension(1, slice.rows);
  image.SetPixelFormat(gdcm::PixelFormat::INT16);
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const double origin[3] = {slice.position.x, slice.position.y, slice.position.z};
  image.SetOrigin(origin);
  image.SetDirectionCosines(slice.orientation.data());
  image.SetSpacing(0, slice.pixelSpacing.y);
  image.SetSpacing(1, slice.pixelSpacing.x);
  image.SetSpacing(2, 1.0);
  image.SetSlope(slice.slope);
  image.SetIntercept(slice.intercept);
  gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
  pixels.SetByteValue(reinterpret_cast<const char*>(slice.stored.data()),
                      static_cast<uint32_t>(slice.stored.size() * sizeof(int16_t)));
  image.SetDataElement(pixels);
  image.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  if (slice.transferSyntax != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(slice.transferSyntax);
    change.SetInput(image);
    if (!change.Change()) return false;
    writer.SetImage(change.GetOutput());
  }
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  gdcm::Attribute<0x0008, 0x0016> sopClass{"1.2.840.10008.5.1.4.1.1.2"};  // CT Image Storage
  ds.Replace(sopClass.GetAsDataElement());
  gdcm::Attribute<0x0008, 0x0018> sopInstance{slice.seriesUid + "." +
                                              std::to_string(slice.instanceNumber)};
  ds.Replace(sopInstance.GetAsDataElement());
  gdcm::Attribute<0x0020, 0x000e> series{slice.seriesUid};
  ds.Replace(series.GetAsDataElement());
  gdcm::Attribute<0x0020, 0x0013> instance{slice.instanceNumber};
  ds.Replace(instance.GetAsDataElement());
  writer.SetFileName(path.c_str());
  if (!writer.Write()) return false;
  // ImageWriter drops a 2-D image's third origin coordinate: ImagePositionPatient is
  // written again whole.
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read()) return false;
  gdcm::Attribute<0x0020, 0x0032> position{{slice.position.x, slice.position.y, slice.position.z}};
  reader.GetFile().GetDataSet().Replace(position.GetAsDataElement());
  gdcm::Writer rewriter;
  rewriter.SetFile(reader.GetFile());
  rewriter.SetFileName(path.c_str());
  return rewriter.Write();
}

}  // namespace volscene::testing
